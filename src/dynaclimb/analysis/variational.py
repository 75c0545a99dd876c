"""The return map's Jacobian DP from the variational equations and saltation matrices.

:func:`dynaclimb.analysis.limitcycle.jacobian_fd` differentiates the leap-to-leap return map P by
central finite differences of whole simulations.  This module computes DP a second,
independent way: it linearises the hybrid flow of one leap, phase by phase.

Coordinates and units
---------------------
Within a contact mode (:mod:`dynaclimb.model.modes`) the state is

    s = (x, y, theta, x_dot, y_dot, theta_dot)      (m, m, rad, m/s, m/s, rad/s)

and phi, phi_dot, phi_ddot are the drive's, functions of the time t.  The mode's vector
field is non-autonomous, so the state is augmented with the time:

    X = (s, t),   X' = F(X) = (s[3:6], q_ddot[0:3](t, s), 1),

with q_ddot from :func:`dynaclimb.model.contact.mode_dynamics` (q = (x, y, theta, phi(t)),
q_dot = (x_dot, y_dot, theta_dot, phi_dot(t))).  All 7 x 7 matrices below act on dX.
(The two work integrals that the simulator also integrates do not feed back into the
motion and are left out.)

The section coordinates are those of :mod:`dynaclimb.analysis.limitcycle`:
z = (theta, theta_dot, varphi) right after a landing impact (rad, rad/s, rad), with
varphi = omega t + phase, mirror-normalised to the right wall.

Method
------
1. ``section_start`` turns z into the start state X0 (landing corner pinned on the right
   wall, at rest; t0 = (varphi - phase) / omega); its derivative dX0/dz (7 x 3) is
   written out in :func:`start_jacobian` (the tests check it against differences of
   ``section_start``).
2. ``limitcycle.leap`` (a ``reference.simulate`` run) gives the mode sequence and approximate
   event times (for paper-sim: stance on the right wall -> lift-off -> flight -> impact on the left).
3. In each mode the flow and its state transition matrix Phi (dX(t) = Phi dX(t_a)) are
   integrated together, Phi' = A(X) Phi with A = dF/dX, by DOP853 at rtol 1e-10.  A is
   taken by central differences of F (steps :data:`FD_REL` of each component's typical
   size); the flow itself is integrated, not differenced.  The time enters F only through
   the drive, so dF/dt is differenced in (phi, phi_dot, phi_ddot) and chained with their
   rates: a difference in t itself would lose the digits of omega t at large t.  Each
   event is re-located on this integration by root finding on its guard near the
   simulator's event time.
4. At an event with guard g (zero at the event; lift-off: the contact's normal force
   lambda_n from ``mode_dynamics``; impact: the gap of the landing corner, ``contact.gap``)
   and reset R (lift-off: the velocity projection onto the new mode, the identity into
   flight; impact: the impulse map q_dot+ = q_dot- + Delta q_dot of
   ``contact.solve_contacts(level="impulse", mu, e)`` followed by that projection), the
   perturbation jumps by the saltation matrix

       S = DR + (F+ - DR F-) dg^T / (dg . F-),

   F- and F+ the augmented fields before and after the event, DR the (finite-difference)
   Jacobian of R in X (R depends on t through phi_dot(t)), dg the gradient of g in X.
5. The section is the landing itself.  S maps a perturbation to the post-event state at the
   *nominal* event time, but z is read at the perturbed trajectory's own landing time,
   dt_e = -dg . dX- / (dg . F-) later; adding F+ dt_e to S dX- gives

       dX_section = DR (I - F- dg^T / (dg . F-)) dX-,

   the reset of the pre-impact perturbation projected along the flow onto the guard.
   From it (theta, theta_dot, t) are read off (x, x_dot, y_dot follow from the pinned
   corner; y is not a section coordinate); varphi = omega t + phase, and a left-wall
   landing flips the signs of theta and theta_dot.

Hence  DP = D_out . DR_land . Pi_land . Phi_n . S_{n-1} ... S_1 . Phi_1 . dX0/dz.

Why one multiplier is zero: the stance that starts each leap is a one-degree-of-freedom
non-autonomous flow in (theta, theta_dot, t), and P depends on the start only through the
stance trajectory it lies on.  Shifting z along the stance's own vector field,
(theta_dot, theta_ddot, omega), moves the start along the same trajectory and leaves the
next landing unchanged, so that vector spans the kernel of DP (checked by
:func:`stance_direction` and the tests).  Equivalently, every leap passes through the
lift-off surface lambda_n = 0, a 2-D set, so P has rank 2.

Supported events: lift-offs and impacts (into stance or, without sticking, into flight),
in any number and order before the first impact on the left wall.  Stick/slip changes and
simultaneous events raise :class:`~dynaclimb.analysis.limitcycle.MapError` (the 3-D section
needs mu = inf and e = 0 anyway); a grazing event (dg . F- = 0) has no saltation matrix.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from dynaclimb.model import contact as ct
from dynaclimb.model import kinematics as model
from dynaclimb.analysis.section import MapError, leap, section_start
from dynaclimb.model.modes import TOUCH_GAP, ModeSystem, mode_label
from dynaclimb.params import ClimberParams

__all__ = ["FD_REL", "Segment", "Jump", "VariationalLeap", "parse_mode_label",
           "saltation_matrix", "state_scales", "extended_scales", "augmented_field",
           "field_jacobian", "start_jacobian", "leap_variational", "jacobian_saltation",
           "stance_direction"]

FD_REL = 6e-6
"""Finite-difference step of A = dF/dX, dg and DR, relative to each component's scale.

About eps^(1/3), the optimum of central differences (truncation ~ h^2, round-off ~ eps/h,
both ~1e-11 relative).  A step of 1e-7 works too but its round-off noise in A (~1e-9,
not smooth in t) makes DOP853's step control work about six times harder, for a less
accurate result."""

_N = 7  # augmented state size: x, y, theta, x_dot, y_dot, theta_dot, t


# ----------------------------------------------------------------------------- helpers

def parse_mode_label(label: str) -> tuple[ct.ContactPoint, ...]:
    """The contacts of a mode from its label (:func:`dynaclimb.model.modes.mode_label`).

    ``"flight"`` -> (); ``"stance[top-right@right:stick]"`` -> (ContactPoint(3, 1, "stick"),).
    """
    if label == "flight":
        return ()
    inner = label[label.index("[") + 1:label.rindex("]")]
    out = []
    for item in inner.split(", "):
        corner, rest = item.split("@")
        wall, state = rest.split(":")
        out.append(ct.ContactPoint(model.CORNERS.index(corner), model.WALLS.index(wall), state))
    out = tuple(out)
    if mode_label(out) != label:
        raise ValueError(f"cannot parse mode label {label!r}")
    return out


def state_scales(params: ClimberParams) -> np.ndarray:
    """Typical sizes of X = (x, y, theta, x_dot, y_dot, theta_dot, t) in SI units.

    Lengths L, angle 1 rad, velocities L omega, rate omega, time 1/omega.  They set the
    finite-difference steps and the integrator's absolute tolerances.
    """
    L, w = params.robot.L, params.drive.omega
    return np.array([L, L, 1.0, L * w, L * w, w, 1.0 / w])


def saltation_matrix(DR: np.ndarray, f_minus: np.ndarray, f_plus: np.ndarray,
                     dg: np.ndarray) -> np.ndarray:
    """S = DR + (f+ - DR f-) dg^T / (dg . f-) for an event with guard gradient ``dg``.

    All arguments are in the augmented coordinates X (time included): ``DR`` the Jacobian
    of the reset, ``f_minus``/``f_plus`` the vector fields before/after, ``dg`` = dg/dX.
    """
    rate = float(dg @ f_minus)
    if rate == 0.0:
        raise MapError("grazing event: the flow is tangent to the guard (dg . f = 0)")
    return DR + np.outer(f_plus - DR @ f_minus, dg) / rate


def _drive(sim: ModeSystem, t: float) -> tuple[np.ndarray, np.ndarray]:
    """(phi, phi_dot, phi_ddot) at t and its time derivative (phi_dot, phi_ddot, phi_dddot)."""
    phi, phi_dot, phi_ddot = sim.drive.phi(t)
    w2 = sim.drive.omega ** 2
    return np.array([phi, phi_dot, phi_ddot]), np.array([phi_dot, phi_ddot, -w2 * phi_dot])


def _extended(X: np.ndarray, sim: ModeSystem) -> np.ndarray:
    """E = (x, y, theta, x_dot, y_dot, theta_dot, phi, phi_dot, phi_ddot) at X = (s, t)."""
    return np.concatenate([X[:6], _drive(sim, X[6])[0]])


def _qs(E: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    return (np.array([E[0], E[1], E[2], E[6]]), np.array([E[3], E[4], E[5], E[7]]), E[8])


def _dyn(sim: ModeSystem, contacts, E: np.ndarray):
    """(q_ddot, tau, wall-frame forces) of the mode at the extended state E."""
    q, qd, phi_ddot = _qs(E)
    return ct.mode_dynamics(q, qd, sim.robot, sim.g, phi_ddot, contacts, sim.mu)


def augmented_field(sim: ModeSystem, contacts, X: np.ndarray) -> np.ndarray:
    """F(X) = (x_dot, y_dot, theta_dot, x_ddot, y_ddot, theta_ddot, 1) in the mode ``contacts``."""
    qdd = _dyn(sim, contacts, _extended(X, sim))[0]
    return np.array([X[3], X[4], X[5], qdd[0], qdd[1], qdd[2], 1.0])


def _fd(fun, E: np.ndarray, h: np.ndarray) -> np.ndarray:
    """Central-difference Jacobian of ``fun`` at E with steps ``h`` (the realised spacing)."""
    cols = []
    for j in range(E.size):
        Ep, Em = E.copy(), E.copy()
        Ep[j] += h[j]
        Em[j] -= h[j]
        cols.append((np.asarray(fun(Ep)) - np.asarray(fun(Em))) / (Ep[j] - Em[j]))
    return np.stack(cols, axis=-1)


def _d_dX(fun, sim: ModeSystem, X: np.ndarray, h: np.ndarray) -> np.ndarray:
    """d fun(E(X)) / dX for a function of the extended state, by the chain rule in t.

    The time enters only through the drive, so d/dt = d/dphi phi_dot + d/dphi_dot phi_ddot
    + d/dphi_ddot phi_dddot.  Differencing in t itself would lose the digits of
    omega t + phase (about 1e-14 rad at varphi ~ 100 rad) against a step of omega h ~ 1e-7.
    """
    E = _extended(X, sim)
    J = _fd(fun, E, h)
    rates = _drive(sim, X[6])[1]
    return np.concatenate([J[..., :6], (J[..., 6:] @ rates)[..., None]], axis=-1)


def field_jacobian(sim: ModeSystem, contacts, X: np.ndarray, h: np.ndarray) -> np.ndarray:
    """A = dF/dX (7 x 7) by central differences (``h``: steps in E); the time row is zero."""
    A = np.zeros((_N, _N))
    A[0:3, 3:6] = np.eye(3)  # d(x, y, theta)'/d(x_dot, y_dot, theta_dot), exact
    A[3:6, :] = _d_dX(lambda E: _dyn(sim, contacts, E)[0][:3], sim, X, h)
    return A


def extended_scales(params: ClimberParams) -> np.ndarray:
    """Typical sizes of E: those of :func:`state_scales` for s, then 1 rad, omega, omega^2."""
    w = params.drive.omega
    return np.concatenate([state_scales(params)[:6], [1.0, w, w * w]])


# ------------------------------------------------------------------------- data types

@dataclass(frozen=True)
class Segment:
    """One mode of the leap: the flow from ``t0`` to ``t1`` and its transition matrix.

    ``Phi`` (7 x 7) maps dX(t0+) to dX(t1-) in the augmented coordinates.
    """

    label: str
    t0: float
    t1: float
    X0: np.ndarray
    X1: np.ndarray
    Phi: np.ndarray


@dataclass(frozen=True)
class Jump:
    """One event between segments (or the landing that ends the leap).

    ``S`` is the saltation matrix, ``DR`` the reset's Jacobian, ``dg`` the guard gradient,
    ``f_minus``/``f_plus`` the augmented fields; ``t_sim`` the simulator's event time and
    ``t`` the re-located one.  For the landing, ``to_section`` = DR (I - f- dg^T / dg.f-)
    maps the pre-impact perturbation to the post-impact one at the perturbed landing time.
    """

    kind: str
    t: float
    t_sim: float
    label_after: str
    S: np.ndarray
    DR: np.ndarray
    dg: np.ndarray
    f_minus: np.ndarray
    f_plus: np.ndarray
    to_section: np.ndarray


@dataclass(frozen=True)
class VariationalLeap:
    """The linearisation of one leap from the section point ``z``.

    Attributes
    ----------
    z, corner : the start section point and its (right-wall) landing corner.
    z_end, corner_end : the landing this integration reaches (mirror-normalised).
    dX0_dz : ndarray (7, 3)   derivative of the start state X0 with respect to z.
    D_out : ndarray (3, 7)    section coordinates of the landing state, d z_end / dX.
    segments, jumps : the modes and the events, in order (the last jump is the landing).
    jacobian : ndarray (3, 3) DP at z.
    """

    z: np.ndarray
    corner: int
    z_end: np.ndarray
    corner_end: int
    dX0_dz: np.ndarray
    D_out: np.ndarray
    segments: tuple[Segment, ...]
    jumps: tuple[Jump, ...]
    jacobian: np.ndarray

    def product(self, saltation: bool = True, drop: tuple[int, ...] = ()) -> np.ndarray:
        """DP assembled from the pieces.

        ``saltation=False`` replaces every jump by the identity (the product of the flows
        alone); ``drop`` replaces only the jumps with these indices.  Either is *not* the
        Jacobian of the map; they exist to show that the events matter.
        """
        M = self.dX0_dz
        for k, seg in enumerate(self.segments):
            M = seg.Phi @ M
            if saltation and k not in drop:
                jump = self.jumps[k]
                M = (jump.to_section if k == len(self.segments) - 1 else jump.S) @ M
        return self.D_out @ M

    @property
    def event_time_error(self) -> float:
        """Largest |re-located - simulated| event time (s)."""
        return max(abs(j.t - j.t_sim) for j in self.jumps)


# --------------------------------------------------------------------------- the leap

def start_jacobian(params: ClimberParams, z: np.ndarray, corner: int) -> np.ndarray:
    """dX0/dz (7 x 3): the derivative of ``section_start``'s state with respect to z.

    The landing corner (offsets a, b along e and n) is pinned on the right wall at rest:
    x = d/2 - (a sin theta + b cos theta), x_dot = -(a cos theta - b sin theta) theta_dot,
    y_dot = (a sin theta + b cos theta) theta_dot, y = 0, t0 = (varphi - phase) / omega.
    """
    theta, theta_dot = float(z[0]), float(z[1])
    a, b = model.corner_offsets(params.robot)[corner]
    s, c = math.sin(theta), math.cos(theta)
    u = a * s + b * c       # corner offset along x
    v = a * c - b * s       # d u / d theta
    D = np.zeros((_N, 3))
    D[0, 0] = -v
    D[2, 0] = 1.0
    D[3, 0], D[3, 1] = u * theta_dot, -v
    D[4, 0], D[4, 1] = v * theta_dot, u
    D[5, 1] = 1.0
    D[6, 2] = 1.0 / params.drive.omega
    return D


def _integrate(sim, contacts, X0, t_stop, params, rtol):
    """Integrate the flow and Phi from X0 (its t = X0[6]) to ``t_stop`` with dense output."""
    h = FD_REL * extended_scales(params)
    scales = state_scales(params)

    def rhs(t, Y):
        X = np.append(Y[:6], t)
        F = augmented_field(sim, contacts, X)
        A = field_jacobian(sim, contacts, X, h)
        Phi = Y[6:].reshape(_N, _N)
        return np.concatenate([F[:6], (A @ Phi).ravel()])

    Y0 = np.concatenate([X0[:6], np.eye(_N).ravel()])
    atol = 1e-12 * np.concatenate([scales[:6], np.outer(scales, 1.0 / scales).ravel()])
    sol = solve_ivp(rhs, (X0[6], t_stop), Y0, method="DOP853", rtol=rtol, atol=atol,
                    dense_output=True, max_step=sim.period * sim.tol.max_step)
    if sol.status != 0:
        raise MapError(f"variational integration failed: {sol.message}")
    return sol


def _locate(sol, guard, t_lo, t_sim, t_hi):
    """Root of ``guard(X)`` on the dense output near the simulator's time ``t_sim``."""
    def g(t):
        return guard(np.append(sol.sol(t)[:6], t))

    width = 1e-9 * (t_hi - t_lo) + 1e-12
    while True:
        a, b = max(t_lo, t_sim - width), min(t_hi, t_sim + width)
        if g(a) > 0.0 >= g(b):
            return brentq(g, a, b, xtol=1e-15, rtol=4 * np.finfo(float).eps)
        if a == t_lo and b == t_hi:
            raise MapError(f"could not re-locate the event near t={t_sim:.12g} s")
        width *= 10.0


def _impact_velocity(sim, pairs, keep_contacts):
    """The landing reset's velocities as a function of E: impulse over ``pairs``, then
    the projection onto the mode entered (the identity for a sticking e = 0 landing)."""
    def R(E):
        q, qd, _ = _qs(E)
        imp = ct.solve_contacts(q, qd, sim.robot, sim.g, 0.0, pairs, mu=sim.mu, e=sim.e,
                                level="impulse")
        if not imp.ok:
            raise MapError(f"impact map undefined: {imp.message}")
        qd = qd + imp.qdd_or_dqd
        if keep_contacts:
            qd = qd + ct.project_velocities(q, qd, sim.robot, keep_contacts, sim.mu)[0]
        return qd[:3]

    return R


def _projection_velocity(sim, new_contacts):
    """A lift-off's reset velocities as a function of E: the projection onto the new mode
    (the identity into flight)."""
    def R(E):
        q, qd, _ = _qs(E)
        if new_contacts:
            qd = qd + ct.project_velocities(q, qd, sim.robot, new_contacts, sim.mu)[0]
        return qd[:3]

    return R


def _reset(sim, velocity, X, h):
    """(R(X), DR): positions and time pass through, the velocities are ``velocity(E)``."""
    Xp = X.copy()
    Xp[3:6] = velocity(_extended(X, sim))
    DR = np.eye(_N)
    DR[3:6, :] = _d_dX(velocity, sim, X, h)
    return Xp, DR


def leap_variational(params: ClimberParams, z: np.ndarray, corner: int, *,
                     rtol: float = 1e-10, engine: str = "auto") -> VariationalLeap:
    """Linearise one leap from the section point ``z`` (landing ``corner`` on the right wall).

    Follows the mode sequence that :func:`dynaclimb.simulation.simulate` finds on ``engine`` (any
    number of stance and flight segments joined by lift-offs and impacts, up to the first sticking
    impact on the left wall, as :func:`dynaclimb.analysis.limitcycle.return_map` does), integrating
    the variational equations in each mode and applying saltation matrices at the events. Raises
    :class:`MapError` where P is undefined or an event kind is not supported (stick/slip changes:
    the 3-D section needs mu = inf).
    """
    z = np.asarray(z, dtype=float)
    p = section_start(params, z, corner)
    sim = ModeSystem(p)
    h = FD_REL * extended_scales(params)
    t0 = p.start.t0
    lp = leap(params, z, corner, engine=engine)  # the mode sequence, and MapError where P is undefined
    traj = lp.traj
    events = [e for e in traj.events[:lp.index + 1] if e.kind != "end"]
    for e in events:
        if e.kind not in ("liftoff", "impact", "touchdown"):
            raise MapError(f"event kind {e.kind!r} at t={e.t:.6g} s is not supported")
    if len({e.t for e in events}) != len(events):
        raise MapError("simultaneous events are not supported")

    st = p.start
    X = np.array([st.x, st.y, st.theta, st.x_dot, st.y_dot, st.theta_dot, t0])
    contacts = parse_mode_label(traj.modes[0])
    segments: list[Segment] = []
    jumps: list[Jump] = []
    t_prev = t0
    for k, ev in enumerate(events):
        t_next = events[k + 1].t if k + 1 < len(events) else ev.t + sim.period
        t_hi = ev.t + 1e-3 * min(sim.period, t_next - ev.t)
        sol = _integrate(sim, contacts, X, t_hi, params, rtol)
        corner_ev = model.CORNERS.index(ev.corner)
        wall_ev = model.WALLS.index(ev.wall)
        after = parse_mode_label(ev.mode_after)

        if ev.kind == "liftoff":
            # guard: the normal force of the contact that lifts off
            i = next(n for n, c in enumerate(contacts) if (c.corner, c.wall) == (corner_ev, wall_ev))

            def guard_E(E, i=i, contacts=contacts):
                return _dyn(sim, contacts, E)[2][i, 0]

            velocity = _projection_velocity(sim, after)
        else:
            # guard: the gap of the landing corner to its wall
            def guard_E(E, c=corner_ev, w=wall_ev):
                return ct.gap(_qs(E)[0], sim.robot, sim.d)[c, w]

            # the impact problem the simulator solved: closed contacts, the new one, and
            # corners within TOUCH_GAP of a wall at the nominal event
            q_ev = np.asarray(ev.q_before)
            pairs = [(c.corner, c.wall) for c in contacts] + [(corner_ev, wall_ev)]
            gaps = ct.gap(q_ev, sim.robot, sim.d)
            pairs += [(cc, ww) for cc in range(4) for ww in range(2)
                      if (cc, ww) not in pairs and gaps[cc, ww] <= TOUCH_GAP]
            velocity = _impact_velocity(sim, pairs, after)

        def guard_X(XX, guard_E=guard_E):
            return guard_E(_extended(XX, sim))

        t_ev = _locate(sol, guard_X, t_prev, ev.t, t_hi)
        Y = sol.sol(t_ev)
        X_minus = np.append(Y[:6], t_ev)
        Phi = Y[6:].reshape(_N, _N)
        segments.append(Segment(mode_label(contacts), t_prev, t_ev, X.copy(), X_minus, Phi))

        X_plus, DR = _reset(sim, velocity, X_minus, h)
        f_minus = augmented_field(sim, contacts, X_minus)
        f_plus = augmented_field(sim, after, X_plus)
        dg = _d_dX(lambda E: np.array([guard_E(E)]), sim, X_minus, h)[0]
        S = saltation_matrix(DR, f_minus, f_plus, dg)
        to_section = DR @ (np.eye(_N) - np.outer(f_minus, dg) / float(dg @ f_minus))
        jumps.append(Jump(ev.kind, t_ev, ev.t, ev.mode_after, S, DR, dg, f_minus, f_plus,
                          to_section))
        X, contacts, t_prev = X_plus, after, t_ev

    # the landing: section coordinates of the post-impact state
    land = events[-1]
    omega, phase = params.drive.omega, params.drive.phase
    D_out = np.zeros((3, _N))
    D_out[0, 2], D_out[1, 5], D_out[2, 6] = 1.0, 1.0, omega
    varphi = omega * X[6] + phase
    c_land = model.CORNERS.index(land.corner)
    if land.wall == "left":  # mirror to the right wall
        D_out[:2] *= -1.0
        z_end = np.array([-X[2], -X[5], varphi - math.pi])
        c_land ^= 1
    else:
        z_end = np.array([X[2], X[5], varphi])

    vl = VariationalLeap(z, corner, z_end, c_land, start_jacobian(params, z, corner), D_out,
                         tuple(segments), tuple(jumps), np.zeros((3, 3)))
    object.__setattr__(vl, "jacobian", vl.product(saltation=True))
    return vl


def jacobian_saltation(params: ClimberParams, z: np.ndarray, corner: int, *,
                       engine: str = "auto") -> np.ndarray:
    """DP at the section point ``z`` (3 x 3) from variational equations and saltation matrices.

    Rows and columns are the section coordinates (theta, theta_dot, varphi) in rad, rad/s,
    rad, so DP[1, 0] is in (rad/s)/rad, DP[0, 1] in s, and so on.  Independent of
    :func:`dynaclimb.analysis.limitcycle.jacobian_fd` except for the event sequence, taken from
    one simulation; see the module docstring for the method.
    """
    return leap_variational(params, z, corner, engine=engine).jacobian


def stance_direction(params: ClimberParams, z: np.ndarray, corner: int) -> np.ndarray:
    """The stance vector field at z in section coordinates, (theta_dot, theta_ddot, omega).

    Moving z along it moves the start along its own stance trajectory, so it lies in the
    kernel of DP: the reason for the zero Floquet multiplier.  Units rad/s, rad/s^2, rad/s.
    """
    p = section_start(params, z, corner)
    sim = ModeSystem(p)
    st = p.start
    s = np.array([st.x, st.y, st.theta, st.x_dot, st.y_dot, st.theta_dot])
    contacts = (ct.ContactPoint(corner, model.WALLS.index("right"), ct.STICK),)
    qdd = sim.dynamics(st.t0, s, contacts)[2]
    return np.array([st.theta_dot, qdd[2], params.drive.omega])
