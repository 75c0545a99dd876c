"""The limit-cycle section of :mod:`dynaclimb.analysis.limitcycle`, compiled: P(z), Newton, DP.

The section is the instant right after a sticking landing, mirror-normalised to the right
wall: z = (theta, theta_dot, varphi), varphi = omega t + phase (rad, rad/s, rad); see
:func:`dynaclimb.analysis.limitcycle.section_start` and ``_normalise``.  :func:`return_map_c`
follows :func:`dynaclimb.analysis.limitcycle.leap` event for event: from the section point it runs
to the first impact on the left wall after which the corner sticks (going on past a
bouncing one), a MapError if the robot comes back to the right wall first, ends with a
status other than completed, or finds no such landing within two forcing periods.

:func:`steady_floquet_c` does what ``limitcycle.limit_cycle`` does with its defaults, in
one compiled call: the state after ``transient`` leaps from params.start (its last sticking
landing), damped Newton on P(z) = z (scaled residual, finite-difference Jacobian, step
halving down to 1e-3), then the central-difference Jacobian DP (relative step 1e-6 of
(1, omega, 1)) at the fixed point with varphi wrapped to [0, 2 pi).
"""

from __future__ import annotations

import math

import numpy as np
from numba import prange

from dynaclimb.simulation.compiled.jit import kernel, parallel_kernel
from dynaclimb.simulation.compiled.loop import OK, UNSUPPORTED, run
from dynaclimb.simulation.compiled.modeset import sticking_stance
from dynaclimb.simulation.compiled.kin import com_y, corner_ab, drive
from dynaclimb.simulation.compiled.layout import D, OMEGA, PHASE

__all__ = ["section_start_c", "return_map_c", "steady_floquet_c", "steady_floquet_many",
           "MAP_CODES"]

MAP_OK, MAP_NO_LANDING, MAP_CAME_BACK, MAP_UNSUPPORTED, MAP_CORNER, MAP_NO_START, MAP_NEWTON = range(7)
MAP_CODES = ("ok", "no sticking landing on the other wall", "the robot bounced off the other wall "
             "and came back", "the compiled engine does not model this leap (fallback needed)",
             "the landing corner changed", "no sticking landing after the transient",
             "the Newton step left the map's domain")


@kernel
def section_start_c(P, z, corner):
    """The start vector (x, y, theta, x_dot, y_dot, theta_dot, t0) of section point z:
    the landing corner on the right wall at rest, the hinge at height 0."""
    theta, thd, varphi = z[0], z[1], z[2]
    a, b = corner_ab(P, corner)
    s, c = math.sin(theta), math.cos(theta)
    st = np.empty(7)
    st[0] = 0.5 * P[D] - (a * s + b * c)
    st[1] = 0.0
    st[2] = theta
    st[3] = -(a * c - b * s) * thd
    st[4] = (a * s + b * c) * thd
    st[5] = thd
    st[6] = (varphi - P[PHASE]) / P[OMEGA]
    return st


@kernel
def return_map_c(P, z, corner, z_out):
    """P(z) into z_out; returns (code, landing corner, dy (m), landing time (s), reason)."""
    st = section_start_c(P, z, corner)
    t0 = st[6]
    t_end = t0 + 4.0 * math.pi / P[OMEGA]
    y0 = com_y(P, 0.0, st[2], drive(P, t0)[0])
    out = run(P, st, np.int64(2), t_end, np.bool_(True), np.bool_(False), np.int64(0), math.inf,
              np.bool_(True))
    status, reason, EV, n_ev = out[0], out[1], out[9], out[10]
    if status != OK:
        # an unsupported state before the landing is the compiled engine's limit, not the map's
        return (MAP_UNSUPPORTED if status == UNSUPPORTED else MAP_NO_LANDING), -1, math.nan, math.nan, reason
    left = False
    for i in range(n_ev):
        kind, c, w, after = EV[i, 1], int(EV[i, 2]), int(EV[i, 3]), EV[i, 24]
        if kind == 0.0 and w == 1 and left:
            return MAP_CAME_BACK, -1, math.nan, math.nan, 0
        if w == 0 and kind == 0.0 and sticking_stance(int(after)):
            t = EV[i, 0]
            th, phi, thd = EV[i, 14], EV[i, 15], EV[i, 18]
            z_out[0] = -th
            z_out[1] = -thd
            z_out[2] = P[OMEGA] * t + P[PHASE] - math.pi
            return MAP_OK, c ^ 1, com_y(P, EV[i, 13], th, phi) - y0, t, 0
        if kind == 0.0 and w == 0:
            left = True
    return MAP_NO_LANDING, -1, math.nan, math.nan, 0


@kernel
def _residual(P, z, corner, F):
    """F = P(z) - z with the landing corner required to stay; (code, dy, reason)."""
    zn = np.empty(3)
    code, cn, dy, _, reason = return_map_c(P, z, corner, zn)
    if code != MAP_OK:
        return code, dy, reason
    if cn != corner:
        return MAP_CORNER, dy, 0
    for i in range(3):
        F[i] = zn[i] - z[i]
    return MAP_OK, dy, 0


@kernel
def jacobian_c(P, z, corner, rel_step, J):
    """DP at z by central differences, steps rel_step (1, omega, 1); returns (code, reason)."""
    zp = np.empty(3)
    zm = np.empty(3)
    Fp = np.empty(3)
    Fm = np.empty(3)
    for j in range(3):
        h = rel_step * (P[OMEGA] if j == 1 else 1.0)
        for i in range(3):
            zp[i] = z[i]
            zm[i] = z[i]
        zp[j] += h
        zm[j] -= h
        code, _, reason = _residual(P, zp, corner, Fp)
        if code != MAP_OK:
            return code, reason
        code, _, reason = _residual(P, zm, corner, Fm)
        if code != MAP_OK:
            return code, reason
        for i in range(3):
            # P(z+) - P(z-) = (F+ + z+) - (F- + z-)
            J[i, j] = ((Fp[i] + zp[i]) - (Fm[i] + zm[i])) / (2.0 * h)
    return MAP_OK, 0


@kernel
def _scaled_norm(P, F):
    return max(abs(F[0]), abs(F[1]) / P[OMEGA], abs(F[2]))


@kernel
def steady_floquet_c(P, start, transient, tol, max_iter, rel_step, z_out, J_out, info):
    """Steady state, symmetric fixed point and DP of one design.

    Fills z_out (3,) with the fixed point (varphi in [0, 2 pi)), J_out (3, 3) with DP there,
    and info = (code, corner, converged, residual, iterations, dy_per_leap, reason,
    transient status, transient residual): the transient run's loop.STATUS index (0
    completed, 1 fell, ...) and the scaled residual |P(z) - z| at its last landing, so that
    a caller can tell a design whose simulation from the start ends early (it falls before
    its steady state) or has not settled from one that has.
    """
    info[:] = math.nan
    out = run(P, start, transient, start[6] + (transient + 10) * 2.0 * math.pi / P[OMEGA],
              np.bool_(True), np.bool_(False), np.int64(0), math.inf, np.bool_(False))
    status, reason, EV, n_ev = out[0], out[1], out[9], out[10]
    info[6] = reason
    info[7] = status
    if status == UNSUPPORTED:
        info[0] = MAP_UNSUPPORTED
        return
    last = -1
    for i in range(n_ev):
        if EV[i, 1] == 0.0 and sticking_stance(int(EV[i, 24])):
            last = i
    if last < 0:
        info[0] = MAP_NO_START
        return
    z = np.empty(3)
    t, c, w = EV[last, 0], int(EV[last, 2]), int(EV[last, 3])
    varphi = P[OMEGA] * t + P[PHASE]
    if w == 1:
        z[0], z[1], z[2], corner = EV[last, 14], EV[last, 18], varphi, c
    else:
        z[0], z[1], z[2], corner = -EV[last, 14], -EV[last, 18], varphi - math.pi, c ^ 1
    info[1] = corner
    F = np.empty(3)
    Fn = np.empty(3)
    zt = np.empty(3)
    A = np.empty((3, 3))
    code, dy, reason = _residual(P, z, corner, F)
    if code != MAP_OK:
        info[0], info[6] = code, reason
        return
    norm = _scaled_norm(P, F)
    info[8] = norm
    it = 0
    while norm > tol and it < max_iter:
        it += 1
        code, reason = jacobian_c(P, z, corner, rel_step, A)
        if code != MAP_OK:
            info[0], info[6] = code, reason
            return
        for i in range(3):
            A[i, i] -= 1.0
        step = np.linalg.solve(A, -F)
        lam = 1.0
        new = math.inf
        dy_new = math.nan
        while True:
            for i in range(3):
                zt[i] = z[i] + lam * step[i]
            code, dy_t, _ = _residual(P, zt, corner, Fn)
            new = _scaled_norm(P, Fn) if code == MAP_OK else math.inf
            dy_new = dy_t
            if new < norm or lam < 1e-3:
                break
            lam *= 0.5
        if not math.isfinite(new):
            info[0], info[3], info[4] = MAP_NEWTON, norm, it
            return
        for i in range(3):
            z[i] = zt[i]
            F[i] = Fn[i]
        dy, norm = dy_new, new
    two_pi = 2.0 * math.pi
    z[2] = np.fmod(z[2], two_pi) + (two_pi if z[2] < 0 else 0.0)
    for i in range(3):
        z_out[i] = z[i]
    info[2] = 1.0 if norm <= tol else 0.0
    info[3], info[4], info[5] = norm, it, dy
    code, reason = jacobian_c(P, z, corner, rel_step, J_out)
    info[0], info[6] = code, reason


@parallel_kernel
def steady_floquet_many(Ps, starts, transient, tol, max_iter, rel_step, Z, Js, infos):
    """:func:`steady_floquet_c` for every row of Ps / starts, in parallel threads."""
    for i in prange(Ps.shape[0]):
        steady_floquet_c(Ps[i], starts[i], transient, tol, max_iter, rel_step, Z[i], Js[i], infos[i])
