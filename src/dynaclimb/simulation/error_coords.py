"""A servo drive's integration coordinates: phi and phi_dot as their tracking errors.

Both engines integrate a servo drive's state (:mod:`dynaclimb.model.servo_modes`) with
phi and phi_dot replaced by

    e = phi - phi_ref(t)   (rad)    and    e_dot = phi_dot - phi_ref_dot(t)   (rad/s),

phi_ref the drive segment's angle; every other entry is the state's own.  The vector
field, the guards, the samples and the state handed back are the state's, in phi: only
the integrator sees e.

Why: the servo's closed loop has a fast mode (eigenvalues -1209 +/- 508i 1/s at paper-sim
under a PD loop placed at wn = 1000 rad/s).  An explicit Runge-Kutta method's local error
on y' = lambda (y - g(t)) + g'(t) holds terms (h lambda)^k h^j g^(j) that do not vanish
when y follows g exactly.  Integrated as phi, the reference phi_ref is such a g, and
DOP853 at rtol 1e-10 took 0.1-0.15 ms steps through a whole flight in which the servo
tracks to round-off (h |lambda| about 0.15: not the method's stability limit).  In e the
forcing leaves the fast coordinates.  On that design a flight then takes some 40 steps
instead of some 190, a stance some 40 instead of 30 (its e is forced by the feed-forward's
free-flight torque, and the absolute tolerance now bounds e itself), and a leap about half
the right-hand-side evaluations, with a smaller integration error
(docs/compiled-engine.md, the servo drive's "What the steps are spent on").

A mode whose joint is held (joint_sign 0) is integrated in phi: there phi' = phi_dot = 0
exactly.  A recorded sample is stepped to (:meth:`_StateSolution.step_to`), not read from
the dense output, whose 7th-order interpolant is much less accurate in the middle of the
long steps the tracking errors allow than the steps' ends.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import DOP853

from dynaclimb.model.servo_modes import PHI, PHI_DOT

__all__ = ["ErrorCoordinates"]


class ErrorCoordinates:
    """The map between a servo drive's state s (phi, phi_dot) and the integrated z (e,
    e_dot) for the run's drive ``drive`` (the paper's :class:`~dynaclimb.params.Drive` or a
    :class:`~dynaclimb.model.drive.DriveSegment`) in a mode whose joint moves.  In a mode
    whose joint is held (``moving`` False) the map is the identity: a held joint is
    integrated in phi, whose phi' = phi_dot = 0 exactly, where e would carry phi_ref's
    motion and phi would drift by its round-off."""

    def __init__(self, drive, moving: bool = True) -> None:
        self.drive = drive
        self.moving = moving

    def _reference(self, t):
        """(phi_ref, phi_ref_dot, phi_ref_ddot) at t, a float or an array of times (zeros for
        a held joint)."""
        if not self.moving:
            zero = np.zeros(np.shape(t))
            return zero, zero, zero
        if np.ndim(t) == 0:
            return self.drive.phi(float(t))
        rows = np.array([self.drive.phi(float(tt)) for tt in np.ravel(t)]).T
        return rows[0], rows[1], rows[2]

    def to_error(self, t: float, s: np.ndarray) -> np.ndarray:
        """z from the state s at time t."""
        phi_r, phid_r, _ = self._reference(t)
        z = np.array(s, dtype=float)
        z[PHI] -= phi_r
        z[PHI_DOT] -= phid_r
        return z

    def from_error(self, t, z: np.ndarray) -> np.ndarray:
        """The state s from z at time t; t may be an array of n times and z (16, n)."""
        phi_r, phid_r, _ = self._reference(t)
        s = np.array(z, dtype=float)
        s[PHI] = s[PHI] + phi_r
        s[PHI_DOT] = s[PHI_DOT] + phid_r
        return s

    def rhs(self, rhs):
        """d z / dt from the state's vector field ``rhs(t, s)``."""
        def rhs_z(t, z):
            phi_r, phid_r, phidd_r = self._reference(t)
            s = np.array(z, dtype=float)
            s[PHI] += phi_r
            s[PHI_DOT] += phid_r
            d = rhs(t, s)
            d[PHI] -= phid_r
            d[PHI_DOT] -= phidd_r
            return d

        return rhs_z

    def event(self, event):
        """A solve_ivp event of the state, ``event(t, s)``, as one of z (its attributes kept)."""
        def event_z(t, z):
            return event(t, self.from_error(t, z))

        event_z.terminal = event.terminal
        event_z.direction = event.direction
        return event_z

    def solution(self, sol, rhs_z) -> _StateSolution:
        """solve_ivp's result in z as one in the state (what the engine reads of it);
        ``rhs_z`` is the field it integrated (:meth:`rhs`), for :meth:`_StateSolution.step_to`."""
        return _StateSolution(sol, self, rhs_z)


class _StateSolution:
    """A solve_ivp result whose t, y, t_events, y_events and dense ``sol`` give the state."""

    def __init__(self, sol, coords: ErrorCoordinates, rhs_z) -> None:
        self._dense = sol.sol
        self._coords = coords
        self._rhs_z = rhs_z
        self.t, self.nfev, self.status, self.message = sol.t, sol.nfev, sol.status, sol.message
        self.y = coords.from_error(sol.t, sol.y)
        self.t_events = sol.t_events or []  # None from a solve_ivp without events
        self.y_events = [np.array([coords.from_error(te, ye) for te, ye in zip(ts, ys)]).reshape(ys.shape)
                         for ts, ys in zip(self.t_events, sol.y_events or [])]

    def sol(self, t):
        """The dense output's state at t (a float, or an array of times: (16, n))."""
        return self._coords.from_error(t, self._dense(t))

    def step_to(self, t: float) -> np.ndarray:
        """The state at t by one DOP853 step from the start of the accepted step that holds t.

        A recorded sample's value: it carries a step's 8th-order local error, where the
        dense output's 7th-order interpolant in the middle of the long steps the tracking
        errors allow was up to 30 times less accurate than the step ends
        (docs/compiled-engine.md, the servo drive's samples; examples/servo_steps.py).
        """
        ts = self._dense.ts
        i = min(max(int(np.searchsorted(ts, t, side="right")) - 1, 0), len(ts) - 2)
        t_k = float(ts[i])
        z_k = self._dense(t_k)
        if t <= t_k:
            return self._coords.from_error(t_k, z_k)
        # tolerances that accept the one step whatever its error: its size is fixed
        step = DOP853(self._rhs_z, t_k, z_k, t, first_step=t - t_k, rtol=1e10, atol=1e10)
        step.step()
        return self._coords.from_error(t, step.y)
