"""Parameters of one run packed into a flat float64 vector for the compiled compiled engine.

The compiled code reads the parameters by index (the names below are module constants,
which numba freezes as literals).  :func:`pack` builds the vector from a validated
:class:`~dynaclimb.params.ClimberParams`; :func:`applicable` says whether the compiled engine's
idealisation holds for it.

=============  =======  =========================================================
index          unit     meaning
=============  =======  =========================================================
W, L           m        body width and length
LP             m        pendulum length l_p
MB, MP         kg       point masses m_b (hinge) and m_p (bob)
HH             m        hinge_height (moves the corner offsets along the body axis)
D              m        channel width d (walls at x = -d/2, +d/2)
HEIGHT         m        channel top (inf: none)
G              m/s^2    g_eff = g sin(incline)
AMP, OMEGA     rad,     drive phi(t) = A sin(omega t + phase)
PHASE          rad/s,
               rad
RTOL, ATOL              integrator tolerances (stance)
MAX_STEP       s        largest integrator step (tolerances.max_step forcing periods)
SAMPLE_DT      s        spacing of the dense samples
ZENO           m/s      zeno_velocity: slower approaches are touchdowns, not impacts
CHATTER_N,              chattering: CHATTER_N events within CHATTER_WIN seconds
CHATTER_WIN    s
MAX_EVENTS              events after which a run stops
FALL           m        fall_distance
PENETRATION    m        corner penetration that means leaving the channel
FSCALE         N        force scale of the contact sign tests (as modes.ModeSystem)
ASCALE         m/s^2    acceleration scale of the contact sign tests
IFSCALE        N s      impulse scale of the impact sign tests
IVSCALE        m/s      velocity scale of the impact sign tests
=============  =======  =========================================================
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.params import ClimberParams

__all__ = ["pack", "applicable", "NPARAM"]

(W, L, LP, MB, MP, HH, D, HEIGHT, G, AMP, OMEGA, PHASE, RTOL, ATOL, MAX_STEP, SAMPLE_DT, ZENO,
 CHATTER_N, CHATTER_WIN, MAX_EVENTS, FALL, PENETRATION, FSCALE, ASCALE, IFSCALE, IVSCALE) = range(26)
NPARAM = 26

REL_TOL = 1e-9
"""The relative sign tolerance of contact.solve_contacts (its ``rel_tol``)."""


def pack(params: ClimberParams) -> np.ndarray:
    """The flat parameter vector of ``params`` (see the module docstring)."""
    r, c, dr, tol = params.robot, params.channel, params.drive, params.tolerances
    g = params.gravity.g_eff
    period = 2 * math.pi / dr.omega
    accel = g + r.l_p * dr.A * dr.omega**2 + 1e-3      # as modes.ModeSystem
    v_scale = r.l_p * dr.A * dr.omega + 1e-3             # as modes.ModeSystem.solve_impulse
    v = np.empty(NPARAM)
    v[W], v[L], v[LP], v[MB], v[MP], v[HH] = r.W, r.L, r.l_p, r.m_b, r.m_p, r.hinge_height
    v[D], v[HEIGHT], v[G] = c.d, c.height, g
    v[AMP], v[OMEGA], v[PHASE] = dr.A, dr.omega, dr.phase
    v[RTOL], v[ATOL], v[MAX_STEP], v[SAMPLE_DT] = tol.rtol, tol.atol, period * tol.max_step, tol.sample_dt
    v[ZENO], v[CHATTER_N], v[CHATTER_WIN] = tol.zeno_velocity, tol.chatter_impacts, tol.chatter_window
    v[MAX_EVENTS], v[FALL], v[PENETRATION] = tol.max_events, tol.fall_distance, tol.penetration
    v[FSCALE], v[ASCALE] = r.m_total * accel, accel
    v[IFSCALE], v[IVSCALE] = r.m_total * v_scale, v_scale
    return v


def applicable(params: ClimberParams) -> tuple[bool, str]:
    """(True, "") when the compiled engine models ``params`` exactly, else (False, why not).

    The compiled engine needs the paper's idealisation: two point masses on a massless body
    (m_body = I_body = I_p = 0), no slip (mu = inf) and perfectly inelastic impacts (e = 0).
    hinge_height, the drive, the channel, gravity, the start and the tolerances may be anything.
    States it does not model (a second corner touching, a Painleve-type contact, a grazing
    touchdown) are found during the run, which then falls back to the reference.
    """
    r, ct = params.robot, params.contact
    reasons = []
    if r.m_body != 0:
        reasons.append(f"robot.m_body = {r.m_body:g} kg (the compiled engine needs a massless body)")
    if r.I_body != 0:
        reasons.append(f"robot.I_body = {r.I_body:g} kg m^2 (needs 0)")
    if r.I_p != 0:
        reasons.append(f"robot.I_p = {r.I_p:g} kg m^2 (needs a point bob, 0)")
    if math.isfinite(ct.mu):
        reasons.append(f"contact.mu = {ct.mu:g} (needs inf: no slip)")
    if ct.e != 0:
        reasons.append(f"contact.e = {ct.e:g} (needs 0: perfectly inelastic impacts)")
    if reasons:
        return False, "compiled engine not applicable: " + "; ".join(reasons)
    return True, ""
