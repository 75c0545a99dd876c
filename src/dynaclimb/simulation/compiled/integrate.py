"""One compiled DOP853 driver for every integrated chart (STICK, SLIDE, GENERIC, SERVO).

It follows scipy's ``solve_ivp(method="DOP853")`` as the reference calls it -- the same
initial step selection, step control, rtol, atol and max_step (:mod:`.rk`) -- and locates
each guard's downward zero on the step's 7th-order dense output by the Illinois variant
of regula falsi, to ~4 eps in t.  Between step ends a gap guard could dip below zero and
recover unseen; where a bound on the corner's acceleration over the step allows such a
dip (below h^2 bound / 8), the step's dense output is scanned on 32 points first.

The chart's vector field and guards are :func:`.charts.rhs` and :func:`.charts.guards`.
A SERVO chart is integrated with phi and phi_dot as the servo's tracking errors
(:func:`.servo.to_errors`, why in :mod:`dynaclimb.simulation.error_coords`, as the
reference integrates it): y, K and the dense output are in those coordinates, and every
state handed to a guard, a sample or the caller is turned back (:func:`_chart_state`).
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.simulation.compiled import rk
from dynaclimb.simulation.compiled.buffers import push_sample
from dynaclimb.simulation.compiled.charts import (N_GUARDS, evaluate, full_state, guard_one, guards, rhs,
                                                  servo_fast_guards, state_size, stick_guards, stick_row)
from dynaclimb.simulation.compiled.jit import inlined_kernel, kernel, nrt_free_kernel
from dynaclimb.simulation.compiled.kin import corner_ab, energies
from dynaclimb.simulation.compiled.layout import ATOL, MAX_STEP, RTOL, SAMPLE_DT
from dynaclimb.simulation.compiled.modeset import SERVO, SLIDE, STICK, n_contacts, pair_of
from dynaclimb.simulation.compiled.servo import (CURRENT, E_CURRENT, E_INT, E_TAU_FF, E_TERMINAL,
                                                 E_VOLTAGE, N_ELECTRICS, E_PHI_REF, electrics, fast_mode,
                                                 fast_row, from_errors, rotor_energy, to_errors)

__all__ = ["run_mode", "record_sample", "STEP_UNDERFLOW", "GUARD_FIRED", "STOPPED", "SERVO_COLS"]

GUARD_FIRED, STOPPED, STEP_UNDERFLOW = 1, 0, -1
"""Outcomes of :func:`run_mode`."""

SERVO_COLS = 11
"""A SERVO chart's sample row has these columns after buffers.SAMPLE_COLS: the state's
e_int, electric, copper, gear, joint_friction and current, then phi_ref, the servo's
voltage, the terminal voltage, the current and the feed-forward torque (the reference's
SERVO_SAMPLES, in its order)."""


@kernel
def record_sample(P, chart, md, cf, t, yv, wm0, wf0, loss, code, SM, n, lam, vt):
    """One dense sample of the chart's state (motor and friction work offset by the run's
    totals at the segment start, wm0 and wf0; a SERVO chart's are cumulative, and its row
    has the SERVO_COLS more)."""
    x, y, th, xd, yd, thd, phi, phid, tau, _, _, _ = evaluate(P, chart, md, cf, t, yv, lam, vt)
    fx = np.zeros(8)
    for i in range(n_contacts(md)):
        k = pair_of(md, i)
        sw = 1.0 if k % 2 == 0 else -1.0
        fx[2 * (k // 2)] += sw * lam[i, 0]
        fx[2 * (k // 2) + 1] += lam[i, 1]
    T, V = energies(P, x, y, th, phi, xd, yd, thd, phid)
    if chart == SERVO:
        T += rotor_energy(P, thd, phid)
    wm = wm0 + (yv[6] if full_state(chart) else yv[2])
    SM, n = push_sample(SM, n, t, x, y, th, phi, xd, yd, thd, phid, code, fx, tau, T, V, wm, loss)
    if chart == SLIDE:
        SM[n - 1, 22] = wf0 + yv[5]
    elif full_state(chart):
        SM[n - 1, 22] = wf0 + yv[7]
    else:
        SM[n - 1, 22] = wf0
    if chart == SERVO:
        _servo_columns(P, cf[0], t, yv, SM[n - 1])
    return SM, n


@kernel
def _servo_columns(P, sign, t, yv, row):
    """A SERVO sample's SERVO_COLS columns (the reference's Trajectory.servo row)."""
    E = np.empty(N_ELECTRICS)
    electrics(P, t, yv, sign, E)
    base = row.shape[0] - SERVO_COLS
    for j in range(CURRENT + 1 - E_INT):
        row[base + j] = yv[E_INT + j]
    row[base + 6], row[base + 7], row[base + 8] = E[E_PHI_REF], E[E_VOLTAGE], E[E_TERMINAL]
    row[base + 9], row[base + 10] = E[E_CURRENT], E[E_TAU_FF]


@inlined_kernel
def _back(P, chart, cf, t, yv):
    """A state in the integrator's coordinates back into the chart's, in place (a SERVO
    chart's tracking errors into phi and phi_dot, its joint's direction cf[0]; any other
    chart's is its own)."""
    if chart == SERVO:
        from_errors(P, cf[0], t, yv)


@inlined_kernel
def _chart_state(P, chart, cf, t, yv, buf):
    """The chart's state at (t, yv), yv in the integrator's coordinates: yv itself, or for a
    SERVO chart a copy in ``buf`` turned back."""
    if chart != SERVO:
        return yv
    for i in range(yv.shape[0]):
        buf[i] = yv[i]
    from_errors(P, cf[0], t, buf)
    return buf


@nrt_free_kernel
def _guard_at(P, chart, md, cf, t, Fd, y_old, t_old, h, yw, k, off, muted, y_thr, gv, gd, lam, vt):
    rk.dense_eval(Fd, y_old, (t - t_old) / h, yw)
    _back(P, chart, cf, t, yw)
    return guard_one(P, chart, md, cf, t, yw, k, off, muted, y_thr, lam, vt)


@nrt_free_kernel
def _root(P, chart, md, cf, Fd, y_old, t_old, h, yw, k, off, muted, y_thr, gv, gd, lam, vt, lo, hi):
    """Zero of guard k on the step's dense output in [lo, hi] (>= 0 at lo, <= 0 at hi)."""
    flo = _guard_at(P, chart, md, cf, lo, Fd, y_old, t_old, h, yw, k, off, muted, y_thr, gv, gd, lam, vt)
    fhi = _guard_at(P, chart, md, cf, hi, Fd, y_old, t_old, h, yw, k, off, muted, y_thr, gv, gd, lam, vt)
    if fhi == 0.0:
        return hi
    side = 0
    for _ in range(200):
        if hi - lo <= 4.4e-16 * max(abs(lo), abs(hi)) + 1e-300:
            break
        tm = (lo * fhi - hi * flo) / (fhi - flo) if fhi != flo else 0.5 * (lo + hi)
        if not (lo < tm < hi):
            tm = 0.5 * (lo + hi)
        fm = _guard_at(P, chart, md, cf, tm, Fd, y_old, t_old, h, yw, k, off, muted, y_thr, gv, gd, lam, vt)
        if fm == 0.0:
            return tm
        if fm > 0.0:
            lo, flo = tm, fm
            if side == -1:
                fhi *= 0.5
            side = -1
        else:
            hi, fhi = tm, fm
            if side == 1:
                flo *= 0.5
            side = 1
    return hi


@kernel
def _dip_radii(P, chart, md, rho):
    """Each pair's corner distance from the point the body turns about over a step: the
    contact corner (STICK, SLIDE) or the hinge (GENERIC, SERVO) (m)."""
    ca, cb = (0.0, 0.0) if full_state(chart) else corner_ab(P, pair_of(md, 0) // 2)
    for k in range(8):
        a, b = corner_ab(P, k // 2)
        rho[k] = math.sqrt((a - ca) ** 2 + (b - cb) ** 2)


@inlined_kernel
def _dip_rates(chart, K, y, y_new):
    """(theta_dot^2, |theta_ddot|, |x_ddot|) bounds over the step from its end stages."""
    i, j = (5, 3) if full_state(chart) else (1, -1)
    w2 = max(y[i] ** 2, y_new[i] ** 2)
    acc = max(abs(K[0, i]), abs(K[rk.N_STAGES, i]))
    xacc = max(abs(K[0, j]), abs(K[rk.N_STAGES, j])) if j >= 0 else 0.0
    return w2, acc, xacc


@kernel
def _first_step(P, chart, md, cf, t, y, f, t_stop, yw, y_new, lam, vt):
    """scipy's select_initial_step (order 7): (step, rhs evaluations)."""
    rtol, atol = P[RTOL], P[ATOL]
    interval = t_stop - t
    h0, d1 = rk.first_trial(y, f, rtol, atol, interval, yw)
    rhs(P, chart, md, cf, t + h0, yw, y_new, lam, vt)
    return rk.first_size(y, f, y_new, h0, d1, rtol, atol, interval, P[MAX_STEP], yw)


@kernel
def _record_step(P, chart, md, cf, path, Fd, y, K, K2, t, t_new, h, yw, t_end, last, next_k, wm0, wf0, loss,
                 code, SM, n_sm, lam, vt):
    """The dense samples of an accepted step [t, t_new] (up to t_end, the step's event or its
    end; ``last``: the segment ends in this step): (SM, n_sm, next sample index).  A SERVO
    chart's come from a step of their own (:func:`_sample_step`), any other's from the
    step's dense output."""
    dt = P[SAMPLE_DT]
    k_cap = math.ceil(t_end / dt)
    while True:
        ts = next_k * dt
        if last:
            if next_k >= k_cap:
                break
        elif ts > t_new:
            break
        if chart == SERVO:
            _sample_step(P, chart, md, cf, path, t, ts - t, y, K, K2, yw, lam, vt)
        else:
            rk.dense_eval(Fd, y, (ts - t) / h, yw)
        _back(P, chart, cf, ts, yw)
        SM, n_sm = record_sample(P, chart, md, cf, ts, yw, wm0, wf0, loss, code, SM, n_sm, lam, vt)
        next_k += 1
    return SM, n_sm, next_k


@kernel
def _sample_step(P, chart, md, cf, path, t, hs, y, K, K2, yw, lam, vt):
    """yw = the state at t + hs by one DOP853 step of size hs from (t, y), K[0] holding f(t, y).

    A servo drive's samples: integrated as tracking errors its steps grow long (3 ms at
    wn = 1000 rad/s), and in their middle the dense output's 7th-order interpolant was up to
    30 times less accurate than the step ends (examples/servo_steps.py), enough to break the
    energy balance at the samples by 3e-9 J; a step of its own carries a step's local error.  The run's
    steps, events and states are not changed (the reference samples alike,
    :meth:`dynaclimb.simulation.error_coords._StateSolution.step_to`).
    """
    for j in range(yw.shape[0]):
        K2[0, j] = K[0, j]
    if hs <= 0.0:
        for j in range(yw.shape[0]):
            yw[j] = y[j]
        return
    stick, servo_fast, contact, corner, wall = path
    if servo_fast:
        _servo_stages(P, contact, corner, wall, cf[0], t, hs, y, K2, yw, 1, rk.N_STAGES)
    else:
        _stages(P, chart, md, cf, t, hs, y, K2, yw, 1, rk.N_STAGES, lam, vt)
    rk.solution(y, K2, hs, yw)


# The stages of a step.  A kernel that calls another compiled function (one numba does not
# inline) increfs and decrefs each of its array arguments, on entry and on exit; a STICK
# stage (charts.rhs through one call) cost 14 such NRT calls, a fifth of a paper-sim run.
# The STICK chart's stage kernels below call nothing that is not inlined, and numba prunes
# all of theirs; the other charts' go through charts.rhs, once per stage.

@inlined_kernel
def _stick_stage_loop(P, k, px, py, t, h, y, K, yw, first, last):
    for s in range(first, last):
        rk.stage_input(y, K, s, h, yw)
        stick_row(P, k, px, py, t + rk.C[s] * h, yw, K, s)


@kernel
def _stick_stages(P, k, px, py, t, h, y, K, yw, first, last):
    """Stages first..last-1 of a STICK step (pinned at pair k's corner at (px, py)) into K."""
    _stick_stage_loop(P, k, px, py, t, h, y, K, yw, first, last)


@kernel
def _stick_trial(P, k, px, py, t, h, y, K, yw, y_new, rtol, atol):
    """A trial STICK step from (t, y) over h (K[0] holds f(t, y)): stages 1..12, the solution
    y_new; returns the error norm."""
    _stick_stage_loop(P, k, px, py, t, h, y, K, yw, 1, rk.N_STAGES)
    rk.solution(y, K, h, y_new)
    stick_row(P, k, px, py, t + h, y_new, K, rk.N_STAGES)
    return rk.error_norm(K, h, y, y_new, rtol, atol)


@inlined_kernel
def _servo_stage_loop(P, contact, corner, wall, sign, t, h, y, K, yw, first, last):
    for s in range(first, last):
        rk.stage_input(y, K, s, h, yw)
        fast_row(P, contact, corner, wall, sign, t + rk.C[s] * h, yw, K, s)


@nrt_free_kernel
def _servo_stages(P, contact, corner, wall, sign, t, h, y, K, yw, first, last):
    """:func:`_stick_stages` of a SERVO mode on the fast path (flight or one sticking corner,
    servo.fast_mode), the joint moving in ``sign``."""
    _servo_stage_loop(P, contact, corner, wall, sign, t, h, y, K, yw, first, last)


@nrt_free_kernel
def _servo_trial(P, contact, corner, wall, sign, t, h, y, K, yw, y_new, rtol, atol):
    """:func:`_stick_trial` of a SERVO mode on the fast path."""
    _servo_stage_loop(P, contact, corner, wall, sign, t, h, y, K, yw, 1, rk.N_STAGES)
    rk.solution(y, K, h, y_new)
    fast_row(P, contact, corner, wall, sign, t + h, y_new, K, rk.N_STAGES)
    return rk.error_norm(K, h, y, y_new, rtol, atol)


@kernel
def _stages(P, chart, md, cf, t, h, y, K, yw, first, last, lam, vt):
    """:func:`_stick_stages` of any chart."""
    for s in range(first, last):
        rk.stage_input(y, K, s, h, yw)
        rhs(P, chart, md, cf, t + rk.C[s] * h, yw, K[s], lam, vt)


@kernel
def _trial(P, chart, md, cf, t, h, y, K, yw, y_new, lam, vt, rtol, atol):
    """:func:`_stick_trial` of any chart."""
    _stages(P, chart, md, cf, t, h, y, K, yw, 1, rk.N_STAGES, lam, vt)
    rk.solution(y, K, h, y_new)
    rhs(P, chart, md, cf, t + h, y_new, K[rk.N_STAGES], lam, vt)
    return rk.error_norm(K, h, y, y_new, rtol, atol)


@inlined_kernel
def _path(chart, md):
    """(stick, servo_fast, contact, corner, wall): how a step of the mode is taken -- a STICK
    mode's or a servo drive's flight or sticking stance (servo.fast_mode: that corner's pair)
    by their own inlined stage kernels, any other by the chart's right-hand side."""
    if chart == SERVO:
        fast, contact, corner, wall = fast_mode(md)
        return False, fast, contact, corner, wall
    return chart == STICK, False, False, 0, 0


@nrt_free_kernel
def _any_trial(P, chart, md, cf, path, k0, t, h, y, K, yw, y_new, lam, vt, rtol, atol):
    """A trial step of the mode by its path (:func:`_path`): its error norm.

    Not inlined: inlined into :func:`run_mode`, which counts references, its nine array
    arguments became nine new variables, each increfed and decrefed (atomically) at every
    trial around the branches numba's pruning pass does not see through (gdb stack samples:
    13 % of a servo run in those counts).  Called, it binds them without counts: the runs
    are the same, bit for bit, paper-sim's 13 % faster and a servo drive's 2 %."""
    stick, servo_fast, contact, corner, wall = path
    if stick:
        return _stick_trial(P, k0, cf[0], cf[1], t, h, y, K, yw, y_new, rtol, atol)
    if servo_fast:
        return _servo_trial(P, contact, corner, wall, cf[0], t, h, y, K, yw, y_new, rtol, atol)
    return _trial(P, chart, md, cf, t, h, y, K, yw, y_new, lam, vt, rtol, atol)


@nrt_free_kernel
def _step_end(P, chart, md, cf, path, k0, t, t_new, h, y, y_new, K, yw, Fd, off, muted, y_thr, g_old, g_new,
              gd, lam, vt, is_open, rho, record, buf):
    """The guards at an accepted step's end into g_new and the step's dense output into Fd
    (three more stages) where it may be needed: (may an event fire, the dense output made)."""
    stick, servo_fast, contact, corner, wall = path
    if stick:
        _stick_stages(P, k0, cf[0], cf[1], t, h, y, K, yw, rk.N_STAGES + 1, 16)
        stick_guards(P, md, cf, t_new, y_new, off, muted, y_thr, g_new, gd, lam, vt)
    elif servo_fast:
        y_end = _chart_state(P, chart, cf, t_new, y_new, buf)
        servo_fast_guards(P, md, cf, t_new, y_end, off, muted, y_thr, g_new, gd, lam, vt, contact, corner,
                          wall)
    else:
        _stages(P, chart, md, cf, t, h, y, K, yw, rk.N_STAGES + 1, 16, lam, vt)
        y_end = _chart_state(P, chart, cf, t_new, y_new, buf)
        guards(P, chart, md, cf, t_new, y_end, off, muted, y_thr, g_new, gd, lam, vt)
    may_fire = _may_fire(chart, K, y, y_new, h, g_old, g_new, is_open, rho)
    # a servo mode takes some 100 steps a leap, most of them with no event and no sample in
    # them: its dense output is made only where one needs it (the same run, bit for bit)
    dense = not servo_fast or record or may_fire
    if servo_fast and dense:
        _servo_stages(P, contact, corner, wall, cf[0], t, h, y, K, yw, rk.N_STAGES + 1, 16)
    if dense:
        rk.dense_prepare(K, h, y, y_new, Fd)
    return may_fire, dense


@kernel
def run_mode(P, chart, md, cf, y0, t0, t_stop, off, muted, y_thr, record, SM, n_sm, wm0, wf0, loss,
             code):
    """Integrate the mode from (t0, y0) to its first guard zero or t_stop.

    Returns (outcome, t, guard, y, nfev, SM, n_sm): GUARD_FIRED with the guard index and its
    time, STOPPED at t_stop (guard -1), or STEP_UNDERFLOW; ``y`` the chart state there.
    With ``record`` the dense samples (segment start, every tolerances.sample_dt, the end)
    are appended to SM.
    """
    rtol, atol = P[RTOL], P[ATOL]
    max_step = P[MAX_STEP]
    dt = P[SAMPLE_DT]
    n = state_size(chart)
    y = y0.copy()
    K = np.zeros((16, n))
    K2 = np.zeros((rk.N_STAGES if record and chart == SERVO else 1, n))
    y_new = np.empty(n)
    yw = np.empty(n)
    f = np.empty(n)
    Fd = np.empty((7, n))
    g_old = np.empty(N_GUARDS)
    g_new = np.empty(N_GUARDS)
    d_old = np.empty(N_GUARDS)
    gv = np.empty(N_GUARDS)
    gd = np.empty(N_GUARDS)
    lam = np.zeros((4, 2))
    vt = np.zeros(4)
    is_open = np.ones(8, dtype=np.bool_)
    for i in range(n_contacts(md)):
        is_open[pair_of(md, i)] = False
    rho = np.empty(8)
    buf = np.empty(n)
    _dip_radii(P, chart, md, rho)
    k0 = pair_of(md, 0)
    path = _path(chart, md)
    t = t0
    nfev = 0
    if record:
        SM, n_sm = record_sample(P, chart, md, cf, t0, y, wm0, wf0, loss, code, SM, n_sm, lam, vt)
    next_k = math.floor(t0 / dt) + 1
    guards(P, chart, md, cf, t, y, off, muted, y_thr, g_old, d_old, lam, vt)
    if chart == SERVO:
        to_errors(P, cf[0], t, y)
    rhs(P, chart, md, cf, t, y, f, lam, vt)
    nfev += 1
    if t_stop - t0 <= 0.0:
        return STOPPED, t0, -1, y0.copy(), nfev, SM, n_sm
    h_abs = _first_step(P, chart, md, cf, t, y, f, t_stop, yw, y_new, lam, vt)
    nfev += 1
    while True:
        h_abs, min_step = rk.bound_step(h_abs, t, max_step)
        rejected = False
        while True:
            if h_abs < min_step:
                return STEP_UNDERFLOW, t, -1, _chart_state(P, chart, cf, t, y, buf), nfev, SM, n_sm
            t_new = min(t + h_abs, t_stop)
            h = t_new - t
            h_abs = abs(h)
            for j in range(n):
                K[0, j] = f[j]
            err = _any_trial(P, chart, md, cf, path, k0, t, h, y, K, yw, y_new, lam, vt, rtol, atol)
            nfev += rk.N_STAGES
            accepted, h_abs = rk.next_step(err, h_abs, rejected)
            if accepted:
                break
            rejected = True
        may_fire, dense = _step_end(P, chart, md, cf, path, k0, t, t_new, h, y, y_new, K, yw, Fd, off, muted,
                                    y_thr, g_old, g_new, gd, lam, vt, is_open, rho, record, buf)
        nfev += 3 if dense else 0
        t_ev, k_ev = math.inf, -1
        if may_fire:
            t_ev, k_ev = _step_events(P, chart, md, cf, Fd, y, y_new, K, t, t_new, h, yw, off, muted, y_thr,
                                      g_old, g_new, gv, gd, lam, vt, is_open, rho)
        if record:
            t_end = t_ev if k_ev >= 0 else t_new
            SM, n_sm, next_k = _record_step(P, chart, md, cf, path, Fd, y, K, K2, t, t_new, h, yw, t_end,
                                            k_ev >= 0 or t_new >= t_stop, next_k, wm0, wf0, loss, code, SM,
                                            n_sm, lam, vt)
        if k_ev >= 0:
            rk.dense_eval(Fd, y, (t_ev - t) / h, yw)
            _back(P, chart, cf, t_ev, yw)
            if record:
                SM, n_sm = record_sample(P, chart, md, cf, t_ev, yw, wm0, wf0, loss, code, SM, n_sm, lam, vt)
            return GUARD_FIRED, t_ev, k_ev, yw.copy(), nfev, SM, n_sm
        if t_new >= t_stop:
            y_end = _chart_state(P, chart, cf, t_new, y_new, buf)
            if record:
                SM, n_sm = record_sample(P, chart, md, cf, t_new, y_end, wm0, wf0, loss, code, SM, n_sm,
                                         lam, vt)
            return STOPPED, t_new, -1, y_end.copy(), nfev, SM, n_sm
        t = t_new
        for i in range(n):
            y[i] = y_new[i]
            f[i] = K[rk.N_STAGES, i]
        for k in range(N_GUARDS):
            g_old[k] = g_new[k]


@inlined_kernel
def _may_dip(g0, g1, rho, w2, acc, xacc, h):
    """Whether an open gap, positive at both ends of the step, could dip below zero inside
    it: its corner's acceleration bound allows a sag of bound h^2 / 8 below the chord."""
    bound = 2.0 * (rho * (w2 + acc) + xacc) + 1e-3
    return min(g0, g1) - bound * h * h / 8.0 <= 0.0


@nrt_free_kernel
def _may_fire(chart, K, y, y_new, h, g_old, g_new, is_open, rho):
    """Whether :func:`_step_events` has anything to look at in the step (a guard's downward
    sign change, or a gap that may dip): the step without one calls no other kernel."""
    w2, acc, xacc = _dip_rates(chart, K, y, y_new)
    for k in range(N_GUARDS):
        if g_old[k] >= 0.0 and g_new[k] <= 0.0:
            return True
        if k < 8 and is_open[k] and g_old[k] > 0.0 and g_new[k] > 0.0 and \
                _may_dip(g_old[k], g_new[k], rho[k], w2, acc, xacc, h):
            return True
    return False


@nrt_free_kernel
def _step_events(P, chart, md, cf, Fd, y, y_new, K, t, t_new, h, yw, off, muted, y_thr, g_old, g_new,
                 gv, gd, lam, vt, is_open, rho):
    """The first guard zero inside the accepted step [t, t_new]: (t, guard), or (inf, -1)."""
    t_ev = math.inf
    k_ev = -1
    w2, acc, xacc = _dip_rates(chart, K, y, y_new)
    for k in range(N_GUARDS):
        if g_old[k] >= 0.0 and g_new[k] <= 0.0:
            tr = _root(P, chart, md, cf, Fd, y, t, h, yw, k, off, muted, y_thr, gv, gd, lam, vt, t, t_new)
            if tr < t_ev:
                t_ev, k_ev = tr, k
        elif k < 8 and is_open[k] and g_old[k] > 0.0 and g_new[k] > 0.0:
            # a gap that dips below zero and recovers inside the step
            if _may_dip(g_old[k], g_new[k], rho[k], w2, acc, xacc, h):
                n_scan = 32
                prev_t = t
                for i in range(1, n_scan):
                    ts = t + h * i / n_scan
                    gs = _guard_at(P, chart, md, cf, ts, Fd, y, t, h, yw, k, off, muted, y_thr, gv, gd,
                                   lam, vt)
                    if gs < 0.0:
                        tr = _root(P, chart, md, cf, Fd, y, t, h, yw, k, off, muted, y_thr, gv, gd, lam,
                                   vt, prev_t, ts)
                        if tr < t_ev:
                            t_ev, k_ev = tr, k
                        break
                    prev_t = ts
    return t_ev, k_ev
