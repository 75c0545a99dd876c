"""Parameters of one run packed into a flat float64 vector for the compiled engine.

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
OFFSET         rad      a drive segment's offset: phi = OFFSET + A sin(omega t + phase) + blend
BT0, BT        s        the blend's start and length (BT = 0: none)
BD0, BD1, BD2  rad, ..  the blend's start values (phi, phi_dot, phi_ddot mismatch at BT0)
BB1..BB3       rad/s..  bounds on the blend's abs(h'), abs(h''), abs(h''')
INTEGRATE      --       1: flight and two sticking corners are integrated, not in closed
                        form (as they are while a blend lasts: the closed forms need a sine)
NFS            --       the number of sine coefficients at FOURIER_S (an offset's)
=============  =======  =========================================================

A servo drive (``drive.kind = "servo"``, :mod:`dynaclimb.model.servo_modes`) adds, after
the Fourier slots:

=============  =======  =========================================================
SERVO          --       1: phi is a degree of freedom driven by the motor (0: prescribed)
M_R            ohm      the motor's terminal resistance
M_KT           N m/A    its torque constant (= back-EMF constant)
M_JM           kg m^2   the rotor's inertia J_m
M_LM           H        the terminal inductance (0: the current follows the voltage)
M_N            --       the gear ratio N
M_ETA          --       the gearbox efficiency
M_B            N m s    viscous joint friction
M_TAUC         N m      Coulomb joint friction
M_VMAX         V        the supply's voltage limit (inf: none)
M_IMAX         A        the driver's current limit (inf: none)
S_KP, S_KD,    V/rad,   the servo's gains
S_KI           ...
S_FF           --       the share of the feed-forward
RATE_SCALE     rad/s    the joint_stop guard's scale, max(A omega, 1e-6) (servo_modes)
=============  =======  =========================================================
"""

from __future__ import annotations

import math

import numpy as np

from dynaclimb.model import rules
from dynaclimb.params import ClimberParams

__all__ = ["pack", "applicable", "set_drive", "NPARAM", "FOURIER_S"]

(W, L, LP, MB, MP, HH, D, HEIGHT, G, AMP, OMEGA, PHASE, RTOL, ATOL, MAX_STEP, SAMPLE_DT, ZENO,
 CHATTER_N, CHATTER_WIN, MAX_EVENTS, FALL, PENETRATION, FSCALE, ASCALE, IFSCALE, IVSCALE,
 MBODY, BCOM, IBODY, IP, MT, MC, MPL, IPH, IBH, KA, KB, KG, NF, MU, EREST, JAMT,
 OFFSET, BT0, BT, BD0, BD1, BD2, BB1, BB2, BB3, INTEGRATE, NFS) = range(53)
FOURIER = 53
"""First of the NF_MAX slots holding the Fourier coefficients h_k of 1 / K22 (:func:`_fourier`)."""
NF_MAX = 64
FOURIER_S = FOURIER + NF_MAX
"""First of the NF_MAX slots holding the sine coefficients b_1, b_3, ... of 1 / K22 that a
drive offset brings (:func:`_fourier`; NFS of them, none without an offset)."""
(SERVO, M_R, M_KT, M_JM, M_LM, M_N, M_ETA, M_B, M_TAUC, M_VMAX, M_IMAX, S_KP, S_KD, S_KI, S_FF,
 RATE_SCALE) = range(FOURIER_S + NF_MAX, FOURIER_S + NF_MAX + 16)
NPARAM = FOURIER_S + NF_MAX + 16




def pack(params: ClimberParams) -> np.ndarray:
    """The flat parameter vector of ``params`` (see the module docstring)."""
    r, c, dr, tol = params.robot, params.channel, params.drive, params.tolerances
    g = params.gravity.g_eff
    period = 2 * math.pi / dr.omega
    fscale, ascale, ifscale, ivscale = rules.scales(r, dr, g)
    v = np.empty(NPARAM)
    v[W], v[L], v[LP], v[MB], v[MP], v[HH] = r.W, r.L, r.l_p, r.m_b, r.m_p, r.hinge_height
    v[D], v[HEIGHT], v[G] = c.d, c.height, g
    v[AMP], v[OMEGA], v[PHASE] = dr.A, dr.omega, dr.phase
    v[RTOL], v[ATOL], v[MAX_STEP], v[SAMPLE_DT] = tol.rtol, tol.atol, period * tol.max_step, tol.sample_dt
    v[ZENO], v[CHATTER_N], v[CHATTER_WIN] = tol.zeno_velocity, tol.chatter_impacts, tol.chatter_window
    v[MAX_EVENTS], v[FALL], v[PENETRATION] = tol.max_events, tol.fall_distance, tol.penetration
    v[FSCALE], v[ASCALE] = fscale, ascale
    v[IFSCALE], v[IVSCALE] = ifscale, ivscale
    v[MBODY], v[BCOM], v[IBODY], v[IP] = r.m_body, r.body_com, r.I_body, r.I_p
    m = r.m_total
    mc, mpl = r.m_body * r.body_com, r.m_p * r.l_p
    iph = r.m_p * r.l_p**2 + r.I_p
    ibh = r.m_body * r.body_com**2 + r.I_body
    v[MT], v[MC], v[MPL], v[IPH], v[IBH] = m, mc, mpl, iph, ibh
    v[MU], v[EREST], v[JAMT] = params.contact.mu, params.contact.e, tol.jam_time * period
    # the flight's rotational inertia about the CoM, K22 = KA - KB cos(phi), and its
    # coupling to the drive, K23 = KG - KB cos(phi) / 2 (flight.py)
    v[KA] = ibh + iph - (mc * mc + mpl * mpl) / m
    v[KB] = 2.0 * mc * mpl / m
    v[KG] = iph - mpl * mpl / m
    v[OFFSET:NFS + 1] = 0.0
    _set_fourier(v, dr.A, 0.0)
    _set_servo(v, params)
    return v


def _set_servo(v: np.ndarray, params: ClimberParams) -> None:
    """The motor's and the servo's constants (zero, and SERVO = 0, for a prescribed drive)."""
    v[SERVO:NPARAM] = 0.0
    if not params.servo_driven:
        return
    m, sv, dr = params.motor, params.servo, params.drive
    v[SERVO] = 1.0
    v[M_R], v[M_KT], v[M_JM], v[M_LM], v[M_N] = m.R, m.k_t, m.J_m, m.L_m, m.N
    v[M_ETA], v[M_B], v[M_TAUC], v[M_VMAX], v[M_IMAX] = m.eta, m.b, m.tau_c, m.v_max, m.i_max
    v[S_KP], v[S_KD], v[S_KI], v[S_FF] = sv.kp, sv.kd, sv.ki, sv.feed_forward
    v[RATE_SCALE] = max(dr.A * dr.omega, 1e-6)


def set_drive(P: np.ndarray, seg) -> None:
    """Write a drive segment (:class:`dynaclimb.model.drive.DriveSegment`) into ``P``, with
    the Fourier series of 1 / K22 along its sine that the closed-form flight needs."""
    P[AMP], P[OMEGA], P[PHASE], P[OFFSET] = seg.A, seg.omega, seg.phase, seg.offset
    P[BT0], P[BT], P[BD0], P[BD1], P[BD2] = seg.t0, seg.blend, seg.d0, seg.d1, seg.d2
    P[BB1], P[BB2], P[BB3] = seg.blend_bounds
    _set_fourier(P, seg.A, seg.offset)


def _set_fourier(v: np.ndarray, A: float, offset: float) -> None:
    cos_k, sin_k = _fourier(v[KA], v[KB], A, offset)
    v[NF], v[NFS] = len(cos_k), len(sin_k)
    v[FOURIER:FOURIER_S + NF_MAX] = 0.0
    v[FOURIER:FOURIER + len(cos_k)] = cos_k
    v[FOURIER_S:FOURIER_S + len(sin_k)] = sin_k


def _cut(c: np.ndarray, ref: float) -> np.ndarray:
    """c up to its first entry below 1e-17 ref (machine precision of the sum)."""
    small = np.flatnonzero(np.abs(c) < 1e-17 * abs(ref))
    return c[: small[0]] if small.size else c


def _fourier(alpha: float, beta: float, A: float, offset: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """The Fourier series of h(u) = 1 / (alpha - beta cos(offset + A sin u)): (h_0, h_1,
    ...) of cos(2 k u), and (b_1, b_3, ...) of sin((2 j + 1) u).

    h(pi - u) = h(u), so its cosine terms are even harmonics and its sine terms odd ones;
    without an offset h is even too, and pi-periodic, and the sine terms vanish.  h is
    analytic, so the coefficients decay geometrically; they are computed from 4 NF_MAX
    samples per period and cut at the first below 1e-17 h_0 (beyond it the FFT's
    round-off).  Without body mass off the hinge (beta = 0) the constant 1 / alpha is all
    there is.
    """
    if beta == 0.0:
        return np.array([1.0 / alpha]), np.zeros(0)
    n = 4 * NF_MAX
    if offset == 0.0:
        u = np.arange(n) * (math.pi / n)
        h = 1.0 / (alpha - beta * np.cos(A * np.sin(u)))
        c = np.fft.rfft(h).real / n
        c[1:] *= 2.0
        return _cut(c[:NF_MAX], c[0]), np.zeros(0)
    u = np.arange(2 * n) * (math.pi / n)
    h = 1.0 / (alpha - beta * np.cos(offset + A * np.sin(u)))
    f = np.fft.rfft(h) / (2 * n)
    cos_all, sin_all = 2.0 * f.real, -2.0 * f.imag
    cos_all[0] = f[0].real
    return _cut(cos_all[0:2 * NF_MAX:2], cos_all[0]), _cut(sin_all[1:2 * NF_MAX:2], cos_all[0])


def applicable(params: ClimberParams) -> tuple[bool, str]:
    """(True, "") when the compiled engine models ``params`` exactly, else (False, why not).

    This is the planes engine's model (this package's loop, stream and return map): the
    channel of two parallel planes under gravity along -y, with any mass distribution (m_b,
    m_body, body_com, I_body, m_p, I_p), hinge_height, friction mu, restitution e, drive,
    start and tolerances.  States it does not decide (a sign test too close to call, a
    grazing contact) are found during the run, whose leaps with them are handed to the
    reference (:mod:`dynaclimb.simulation.handover`).  An ``[environment]`` (polyline walls,
    pegs) or a ``gravity.direction`` other than 0 is outside it: such runs are simulated by
    the compiled scene engine (:mod:`dynaclimb.simulation.compiled.scene`, which
    :func:`dynaclimb.simulation.simulate` takes for them with engine "auto" or "compiled"),
    and what needs the planes engine itself (stream, the return map) refuses them.  A servo
    drive is the compiled servo engine's (:mod:`.servo_loop`, which :func:`.api.simulate`
    runs, and the leap stepper steps); stream, the return map and the sample stepper refuse it.
    """
    if params.environment is not None:
        return False, (f"environment {params.environment.name!r}: the compiled planes engine models "
                       "the parallel planes only (simulate runs it on the compiled scene engine); "
                       "allowed here: no [environment]")
    if getattr(params.gravity, "direction", 0.0) != 0.0:
        return False, (f"gravity.direction = {params.gravity.direction:g}: the compiled planes engine "
                       "models gravity along -y only (simulate runs it on the compiled scene engine); "
                       "allowed here: gravity.direction = 0")
    if params.servo_driven:
        return False, ("drive.kind = 'servo': the compiled planes engine's stream, return map and "
                       "sample stepper model the prescribed drive (simulate runs a servo drive on the "
                       "compiled servo engine, LeapStepper steps it); allowed here: "
                       "drive.kind = 'prescribed'")
    return True, ""
