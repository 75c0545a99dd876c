"""Two sticking corners: the body is fixed, only the pendulum moves (the FIXED chart).

Two corners that stick -- on the same wall (the paper's two-point stance) or on opposite
walls (wedged) -- leave the body no degree of freedom: x, y and theta stay at their values
on entry, and the bob follows the drive.  The wall forces (wall frame: normal n,
tangential t) balance the bob's inertia and the weight in the (x, y, theta) rows of eq. (1),

    A lam = b(t),   lam = (n_1, t_1, n_2, t_2),
    A = [[s_1, 0, s_2, 0], [0, 1, 0, 1], [s_1 jx_1, jy_1, s_2 jx_2, jy_2]]     (3 x 4, constant)
    b = M[:3, phi] phi_ddot + N[:3]  at theta_dot = 0
      = (m_p l_p (sin psi)'', m_p l_p (cos psi)'' + m g_eff,
         I_ph phi'' - g_eff (m_body body_com sin theta + m_p l_p sin psi))

(s_i the wall sign of corner i, (jx_i, jy_i) = (a cos theta - b sin theta, -a sin theta -
b cos theta) the theta column of its Jacobian).  Three equations in four unknowns: the
reference solves this rank-deficient system by least squares (numpy.linalg.lstsq), i.e.
the least-norm solution, and the same one in closed form is lam = A^T (A A^T)^-1 b.
A A^T does not depend on the walls (s_i^2 = 1), so one formula serves both.

The motor torque is the phi row, tau = I_ph phi'' - g_eff m_p l_p sin psi, and the motor
work is the bob's energy change, W = [I_ph phi'^2 / 2 + m_p g_eff l_p cos psi].

Each force is a fixed linear functional of b(t), an explicit function of time, so each
guard -- a normal force reaching zero (lift-off), a sticking force reaching the friction
cone (slip onset, mu n_i - |t_i|), the CoM reaching its fall or top level -- is found by
safe marching (a bound on the guard's second derivative excludes a zero within the first
root of g + g' h - K h^2 / 2) and a safeguarded Newton iteration to ~1e-16 s.  The gaps of
the other pairs are constant.  The guards use the indices of :mod:`.charts` (8 + i lift-off,
12 + i slip onset, 20 fall, 21 top).

The same least-norm split gives the impact that stops the body on two corners at once:
b = -M3 v, Lambda = A^T (A A^T)^-1 b.
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.simulation.compiled.buffers import push_sample
from dynaclimb.simulation.compiled.charts import FALL, LIFT0, ONSET0, TOP
from dynaclimb.simulation.compiled.jit import kernel
from dynaclimb.simulation.compiled.kin import com_y, corner_ab, drive, drive_jerk, energies, wall_sign
from dynaclimb.simulation.compiled.layout import FSCALE, G, HEIGHT, IPH, MC, MPL, MT, MU, OMEGA, SAMPLE_DT
from dynaclimb.simulation.compiled.modeset import pair_of
from dynaclimb.simulation.compiled.roots import MAX_NEWTON, newton_step

__all__ = ["weights", "forces", "run_fixed", "bob_energy", "GRAZING", "TOO_CLOSE"]

GRAZING, TOO_CLOSE = -1, -2
"""Outcomes of :func:`run_fixed` the engine does not decide: a guard that starts at or
below zero or grazes zero, and a lift-off guard that starts within the tolerance band."""
_MAX_MARCH = 20000
_NG = 6
"""Local guards: lift-off 0, 1; slip onset 0, 1; fall; top."""
_INDEX = (LIFT0, LIFT0 + 1, ONSET0, ONSET0 + 1, FALL, TOP)


@kernel
def _jcol(P, corner, th):
    a, b = corner_ab(P, corner)
    s, c = math.sin(th), math.cos(th)
    return a * c - b * s, -a * s - b * c


@kernel
def weights(P, c1, w1, c2, w2, th, out):
    """Fill out (4, 3) with the rows of A^T (A A^T)^-1: lam = out @ b (least norm)."""
    jx1, jy1 = _jcol(P, c1, th)
    jx2, jy2 = _jcol(P, c2, th)
    # G = A A^T (symmetric 3 x 3, the same for any walls), inverse by cofactors
    g00, g01, g02 = 2.0, 0.0, jx1 + jx2
    g11, g12 = 2.0, jy1 + jy2
    g22 = jx1 * jx1 + jy1 * jy1 + jx2 * jx2 + jy2 * jy2
    c00 = g11 * g22 - g12 * g12
    c01 = -(g01 * g22 - g12 * g02)
    c02 = g01 * g12 - g11 * g02
    c11 = g00 * g22 - g02 * g02
    c12 = -(g00 * g12 - g01 * g02)
    c22 = g00 * g11 - g01 * g01
    det = g00 * c00 + g01 * c01 + g02 * c02
    i00, i01, i02 = c00 / det, c01 / det, c02 / det
    i11, i12, i22 = c11 / det, c12 / det, c22 / det
    # A^T rows: n_i -> (s_i, 0, s_i jx_i), t_i -> (0, 1, jy_i)
    for r in range(2):
        s = wall_sign(w1 if r == 0 else w2)
        jx = jx1 if r == 0 else jx2
        jy = jy1 if r == 0 else jy2
        out[2 * r, 0] = s * (i00 + jx * i02)
        out[2 * r, 1] = s * (i01 + jx * i12)
        out[2 * r, 2] = s * (i02 + jx * i22)
        out[2 * r + 1, 0] = i01 + jy * i02
        out[2 * r + 1, 1] = i11 + jy * i12
        out[2 * r + 1, 2] = i12 + jy * i22


@kernel
def _terms(P, th, t):
    """(b0, b1, b2, b0', b1', b2', phi, phi_dot, phi_ddot, psi) at t with the body fixed."""
    phi, phid, phidd = drive(P, t)
    phiddd = -P[OMEGA] * P[OMEGA] * phid          # a sinusoid: phi_dddot = -omega^2 phi_dot
    psi = th + phi
    sp, cp = math.sin(psi), math.cos(psi)
    g, mpl, iph = P[G], P[MPL], P[IPH]
    s2 = -sp * phid * phid + cp * phidd                         # d2/dt2 sin psi
    c2 = -cp * phid * phid - sp * phidd                         # d2/dt2 cos psi
    s3 = -cp * phid ** 3 - 3.0 * sp * phid * phidd + cp * phiddd
    c3 = sp * phid ** 3 - 3.0 * cp * phid * phidd - sp * phiddd
    b0 = mpl * s2
    b1 = mpl * c2 + P[MT] * g
    b2 = iph * phidd - g * (P[MC] * math.sin(th) + mpl * sp)
    return b0, b1, b2, mpl * s3, mpl * c3, iph * phiddd - g * mpl * cp * phid, phi, phid, phidd, psi


@kernel
def forces(P, th, t, Wt):
    """(n_1, t_1, n_2, t_2, tau, phi, phi_dot, psi) at t; Wt from :func:`weights`."""
    b0, b1, b2, _d0, _d1, _d2, phi, phid, phidd, psi = _terms(P, th, t)
    lam = np.empty(4)
    for r in range(4):
        lam[r] = Wt[r, 0] * b0 + Wt[r, 1] * b1 + Wt[r, 2] * b2
    tau = P[IPH] * phidd - P[G] * P[MPL] * math.sin(psi)
    return lam[0], lam[1], lam[2], lam[3], tau, phi, phid, psi


@kernel
def _guards(P, th, y, y_thr, t, Wt, stick, muted, vals, ders):
    """Values and rates of the local guards (``_NG``; 1 and 0 where a guard is off)."""
    b0, b1, b2, d0, d1, d2, phi, phid, phidd, psi = _terms(P, th, t)
    fs = P[FSCALE]
    mu = P[MU]
    for i in range(2):
        n = Wt[2 * i, 0] * b0 + Wt[2 * i, 1] * b1 + Wt[2 * i, 2] * b2
        nd = Wt[2 * i, 0] * d0 + Wt[2 * i, 1] * d1 + Wt[2 * i, 2] * d2
        tt = Wt[2 * i + 1, 0] * b0 + Wt[2 * i + 1, 1] * b1 + Wt[2 * i + 1, 2] * b2
        td = Wt[2 * i + 1, 0] * d0 + Wt[2 * i + 1, 1] * d1 + Wt[2 * i + 1, 2] * d2
        vals[i], ders[i] = (1.0, 0.0) if muted[i] else (n / fs, nd / fs)
        if math.isfinite(mu):
            sg = 1.0 if tt >= 0.0 else -1.0
            vals[2 + i], ders[2 + i] = (mu * n - abs(tt)) / fs, (mu * nd - sg * td) / fs
        else:
            vals[2 + i], ders[2 + i] = 1.0, 0.0
    ycom = com_y(P, y, th, phi)
    ycd = -P[MPL] / P[MT] * math.sin(psi) * phid
    vals[4], ders[4] = ycom - y_thr, ycd
    vals[5], ders[5] = (P[HEIGHT] - ycom, -ycd) if P[HEIGHT] < math.inf else (1.0, 0.0)


@kernel
def _bounds(P, Wt, muted):
    """Bounds of |g''| of the local guards over all time."""
    a, b, c = drive_jerk(P)
    d = c * P[OMEGA]                              # A omega^4
    B2 = a * a + b
    B4 = a ** 4 + 6.0 * a * a * b + 3.0 * b * b + 4.0 * a * c + d
    mpl, g = P[MPL], P[G]
    e = (mpl * B4, mpl * B4, P[IPH] * d + g * mpl * B2)
    fs = P[FSCALE]
    K = np.zeros(_NG)
    mu = P[MU]
    for i in range(2):
        kn = (abs(Wt[2 * i, 0]) * e[0] + abs(Wt[2 * i, 1]) * e[1] + abs(Wt[2 * i, 2]) * e[2]) / fs
        kt = (abs(Wt[2 * i + 1, 0]) * e[0] + abs(Wt[2 * i + 1, 1]) * e[1] + abs(Wt[2 * i + 1, 2]) * e[2]) / fs
        K[i] = 0.0 if muted[i] else kn
        K[2 + i] = mu * kn + kt if math.isfinite(mu) else 0.0
    K[4] = K[5] = P[MPL] / P[MT] * B2
    for i in range(_NG):
        K[i] = K[i] * (1.0 + 1e-12) + 1e-300
    return K


@kernel
def _refine(P, th, y, y_thr, Wt, stick, muted, k, lo, hi, vals, ders):
    """Root of local guard k in [lo, hi] (> 0 at lo, <= 0 at hi): safeguarded Newton."""
    x = hi
    for _ in range(MAX_NEWTON):
        _guards(P, th, y, y_thr, x, Wt, stick, muted, vals, ders)
        done, x, lo, hi = newton_step(x, vals[k], ders[k], lo, hi)
        if done:
            break
    return x


@kernel
def bob_energy(P, th, t):
    """I_ph phi'^2 / 2 + m_p g l_p cos psi: the bob's energy with the body fixed; the motor
    work in the FIXED chart is its change (J)."""
    phi, phid, _ = drive(P, t)
    return 0.5 * P[IPH] * phid * phid + P[G] * P[MPL] * math.cos(th + phi)


@kernel
def _record(P, md, x, y, th, t, Wt, wm, wf, loss, code, SM, n):
    n1, t1, n2, t2, tau, phi, phid, psi = forces(P, th, t, Wt)
    fx = np.zeros(8)
    for i, (nn, tt) in enumerate(((n1, t1), (n2, t2))):
        k = pair_of(md, i)
        fx[2 * (k // 2)] += wall_sign(k % 2) * nn
        fx[2 * (k // 2) + 1] += tt
    T, V = energies(P, x, y, th, phi, 0.0, 0.0, 0.0, phid)
    SM, n = push_sample(SM, n, t, x, y, th, phi, 0.0, 0.0, 0.0, phid, code, fx, tau, T, V, wm, loss)
    SM[n - 1, 22] = wf
    return SM, n


@kernel
def _march(P, th, y, y_thr, Wt, stick, muted, K, t0, t_stop, vals, ders):
    """(outcome, t, local guard): the first downward zero of a local guard by safe marching."""
    steps = np.empty(_NG)
    t = t0
    for _ in range(_MAX_MARCH):
        if t >= t_stop:
            return 0, t_stop, -1
        _guards(P, th, y, y_thr, t, Wt, stick, muted, vals, ders)
        k_min = 0
        for k in range(_NG):
            f, fd = vals[k], ders[k]
            if f <= 0.0:
                return 1, t, k      # the march approaches zeros from above: only round-off lands here
            steps[k] = 2.0 * f / (math.sqrt(fd * fd + 2.0 * K[k] * f) - fd)
            if steps[k] < steps[k_min]:
                k_min = k
        h_second = math.inf
        for k in range(_NG):
            if k != k_min and steps[k] < h_second:
                h_second = steps[k]
        f, fd = vals[k_min], ders[k_min]
        if fd < 0.0 and f < 1e-4:
            tp = t + min(2.0 * f / -fd + 1e-15, h_second, t_stop - t)
            _guards(P, th, y, y_thr, tp, Wt, stick, muted, vals, ders)
            if vals[k_min] <= 0.0:
                return 1, _refine(P, th, y, y_thr, Wt, stick, muted, k_min, t, tp, vals, ders), k_min
        h = min(steps[k_min], t_stop - t)
        t = min(t + h, t_stop) if h > 0.0 else t_stop
    return GRAZING, t, -1


@kernel
def run_fixed(P, md, x, y, th, t0, t_stop, y_thr, muted, record, SM, n_sm, wm0, wf0, loss, code):
    """The FIXED chart from t0 to its first guard zero or t_stop.

    Returns (outcome, t, guard, work, SM, n_sm): outcome 1 when ``guard`` (a chart guard
    index of :mod:`.charts`) fired at t, 0 at t_stop, GRAZING or TOO_CLOSE (module
    constants) where the engine hands over; ``work`` is the motor work (J).
    """
    c1, w1 = pair_of(md, 0) // 2, pair_of(md, 0) % 2
    c2, w2 = pair_of(md, 1) // 2, pair_of(md, 1) % 2
    Wt = np.empty((4, 3))
    weights(P, c1, w1, c2, w2, th, Wt)
    stick = np.ones(2, dtype=np.bool_)
    K = _bounds(P, Wt, muted)
    vals = np.empty(_NG)
    ders = np.empty(_NG)
    e0 = bob_energy(P, th, t0)
    _guards(P, th, y, y_thr, t0, Wt, stick, muted, vals, ders)
    for k in range(_NG):
        if vals[k] <= 0.0:
            return GRAZING, t0, -1, 0.0, SM, n_sm
    for k in range(4):
        if vals[k] <= 1.5e-9:
            return TOO_CLOSE, t0, -1, 0.0, SM, n_sm
    outcome, t_ev, k_ev = _march(P, th, y, y_thr, Wt, stick, muted, K, t0, t_stop, vals, ders)
    if outcome == GRAZING:
        return GRAZING, t_ev, -1, 0.0, SM, n_sm
    if outcome == 1:
        # a grazing zero (a force touches zero and recovers) is not an event the reference's
        # step-end sign test would see reliably: hand over
        _guards(P, th, y, y_thr, t_ev, Wt, stick, muted, vals, ders)
        if k_ev < 4 and abs(ders[k_ev]) < 1e-6 * P[OMEGA]:
            return GRAZING, t_ev, -1, 0.0, SM, n_sm
    if record:
        dt = P[SAMPLE_DT]
        SM, n_sm = _record(P, md, x, y, th, t0, Wt, wm0, wf0, loss, code, SM, n_sm)
        for kk in range(math.floor(t0 / dt) + 1, math.ceil(t_ev / dt)):
            ts = kk * dt
            SM, n_sm = _record(P, md, x, y, th, ts, Wt, wm0 + bob_energy(P, th, ts) - e0, wf0, loss, code,
                               SM, n_sm)
        SM, n_sm = _record(P, md, x, y, th, t_ev, Wt, wm0 + bob_energy(P, th, t_ev) - e0, wf0, loss, code,
                           SM, n_sm)
    guard = _INDEX[k_ev] if outcome == 1 else -1
    return outcome, t_ev, guard, bob_energy(P, th, t_ev) - e0, SM, n_sm
