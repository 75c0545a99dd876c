"""A prescribed hinge angle built of segments, for controllers that change the drive mid-run.

The paper's drive is one sine, phi(t) = A sin(omega t + phase) (:class:`dynaclimb.params.Drive`).
A controller sets the drive anew at its decisions; each setting starts a *segment* at its
join time t_j (s):

    phi(t) = offset + A sin(omega t + phase) + h(t - t_j)        for t >= t_j

* A (rad), omega (rad/s), offset (rad): the segment's amplitude, frequency and mean angle,
  the controller's choice;
* phase (rad): chosen at the join so that the oscillation's angle omega t + phase goes on
  where the previous segment's was (a change of frequency does not restart the swing);
* h: the *blend*, a quintic over tau in [0, T_b] (T_b = ``blend``, s; default three
  sixteenths of a period of the new sine, BLEND_QUARTERS) that starts at the mismatch
  (d0, d1, d2) between the previous segment's (phi, phi_dot, phi_ddot) and the new sine's
  at t_j, and ends at zero with zero first and second derivatives.

So phi, phi_dot and phi_ddot are continuous across every join (the drive is C2 there), and
the drive adds no impulsive torque: the motor torque, which follows phi_ddot, does not even
jump.  phi_dddot jumps at t_j and at t_j + T_b.  A segment whose A, omega and offset equal the
running one's is no join: the open-loop drive stays the paper's sine exactly.

``speed_bounds`` gives bounds on |phi_dot|, |phi_ddot| and |phi_dddot| over all time (the
blend's from the sums of its basis polynomials' |coefficients|), which the compiled engine's
step and travel bounds use.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from dynaclimb.errors import ParameterError

__all__ = ["DriveSegment", "from_drive", "join", "kink_after", "BLEND_QUARTERS", "MAX_ABS_PHI"]

BLEND_QUARTERS = 0.75
"""The default blend lasts this many quarter periods of the new segment's sine (three
sixteenths of a period: 16.8 ms at omega = 70 rad/s).  It then ends within the stance of the
paper's gait, which lasts 18 ms of each 45 ms leap, so that the flight keeps its closed form
(the compiled engine integrates the part of a flight that falls inside a blend); and it is
smooth enough that the stance takes few integration steps.  A shorter blend costs more
steps in the stance, a longer one an integrated flight (``benchmarks/bench_stepper.py
--blend``)."""

MAX_ABS_PHI = math.pi
"""rad: |offset| + A must stay below this (the pendulum never swings over the hinge)."""

# the quintic blend's basis on s in [0, 1] (coefficients, lowest power first): B0 starts at
# 1, B1 with slope 1, B2 with second derivative 1; all three end at 0 with zero first and
# second derivatives
_BASIS = [np.polynomial.Polynomial(c) for c in ([1, 0, 0, -10, 15, -6], [0, 1, 0, -6, 8, -3],
                                                 [0, 0, 0.5, -1.5, 1.5, -0.5])]
_DERIVS = [[list(b.deriv(k).coef) if k else list(b.coef) for b in _BASIS] for k in range(4)]
"""_DERIVS[k][i]: the coefficients of the k-th derivative of basis polynomial i."""


def _horner(coef: list, s: float) -> float:
    out = 0.0
    for c in reversed(coef):
        out = out * s + c
    return out


def _blend(d0: float, d1: float, d2: float, T: float, u: float, k: int) -> float:
    """The k-th time derivative of the blend at s = u (T its length, s)."""
    b0, b1, b2 = (_horner(c, u) for c in _DERIVS[k])
    return (d0 * b0 + d1 * T * b1 + d2 * T * T * b2) / T ** k


_SUMS = [[sum(abs(c) for c in _DERIVS[k][i]) for i in range(3)] for k in range(4)]
"""_SUMS[k][i]: the sum of |coefficients| of the k-th derivative of basis polynomial i, a
bound on its |value| over s in [0, 1]."""


def _bound(d0: float, d1: float, d2: float, T: float, k: int) -> float:
    """A bound on |the blend's k-th time derivative| over its window, by the triangle
    inequality over its three terms (each bounded by :data:`_SUMS`)."""
    b0, b1, b2 = _SUMS[k]
    return (abs(d0) * b0 + abs(d1) * T * b1 + abs(d2) * T * T * b2) / T ** k


@dataclass(frozen=True, slots=True)
class DriveSegment:
    """One segment of a prescribed drive (module docstring); its fields in rad, rad/s and s."""

    A: float
    omega: float
    phase: float = 0.0
    offset: float = 0.0
    t0: float = 0.0
    """s: the join time; the blend runs over [t0, t0 + blend]."""
    blend: float = 0.0
    d0: float = 0.0
    """rad: the blend's start, the previous segment's phi less the new sine's at t0."""
    d1: float = 0.0
    """rad/s: the same for phi_dot."""
    d2: float = 0.0
    """rad/s^2: the same for phi_ddot."""
    blend_bounds: tuple = field(default=(0.0, 0.0, 0.0), compare=False)
    """Bounds on the blend's |h'|, |h''|, |h'''| (rad/s, rad/s^2, rad/s^3)."""

    def phi(self, t: float) -> tuple[float, float, float]:
        """(phi, phi_dot, phi_ddot) at time t (rad, rad/s, rad/s^2)."""
        arg = self.omega * t + self.phase
        s, c = math.sin(arg), math.cos(arg)
        A, w = self.A, self.omega
        p, pd, pdd = self.offset + A * s, A * w * c, -A * w * w * s
        tau = t - self.t0
        if self.blend > 0.0 and 0.0 <= tau < self.blend:
            T, u = self.blend, tau / self.blend
            p += _blend(self.d0, self.d1, self.d2, T, u, 0)
            pd += _blend(self.d0, self.d1, self.d2, T, u, 1)
            pdd += _blend(self.d0, self.d1, self.d2, T, u, 2)
        return p, pd, pdd

    def angle(self, t: np.ndarray) -> np.ndarray:
        """phi at many times at once (rad), for the reference's scans between steps."""
        t = np.asarray(t, dtype=float)
        out = self.offset + self.A * np.sin(self.omega * t + self.phase)
        if self.blend > 0.0:
            tau = t - self.t0
            inside = (tau >= 0.0) & (tau < self.blend)
            if np.any(inside):
                u = tau[inside] / self.blend
                T = self.blend
                out = out.copy()
                b0, b1, b2 = _BASIS
                out[inside] += self.d0 * b0(u) + self.d1 * T * b1(u) + self.d2 * T * T * b2(u)
        return out

    def speed_bounds(self) -> tuple[float, float, float]:
        """Bounds on |phi_dot|, |phi_ddot|, |phi_dddot| over all time."""
        A, w = self.A, self.omega
        b1, b2, b3 = self.blend_bounds
        return A * w + b1, A * w * w + b2, A * w ** 3 + b3


def kink_after(drive, t: float) -> float:
    """The end of ``drive``'s blend if it lies after t (s), where phi_dddot jumps: an
    integration stops there and goes on after it, so that no step spans the kink; inf for
    the paper's sine or a blend that is over."""
    blend = getattr(drive, "blend", 0.0)
    if blend > 0.0 and t < drive.t0 + blend:
        return drive.t0 + blend
    return math.inf


def from_drive(drive) -> DriveSegment:
    """The paper's drive (:class:`dynaclimb.params.Drive`) as the one segment of a run."""
    return DriveSegment(A=float(drive.A), omega=float(drive.omega), phase=float(drive.phase))


def _check(A: float, omega: float, offset: float, blend: float | None) -> None:
    for name, v in (("A", A), ("omega", omega), ("offset", offset)):
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            raise ParameterError(f"drive segment {name} = {v!r}: allowed a finite number; give one")
    if not 0.0 <= A:
        raise ParameterError(f"drive segment A = {A:g} rad: allowed A >= 0; give a non-negative amplitude")
    if not omega > 0.0:
        raise ParameterError(f"drive segment omega = {omega:g} rad/s: allowed omega > 0; "
                             "give a positive frequency")
    if not abs(offset) + A < MAX_ABS_PHI:
        raise ParameterError(f"drive segment |offset| + A = {abs(offset) + A:g} rad: allowed below pi "
                             "(the pendulum never swings over the hinge); lower A or the offset")
    if blend is not None and not (isinstance(blend, (int, float)) and math.isfinite(blend) and blend >= 0.0):
        raise ParameterError(f"drive segment blend = {blend!r} s: allowed a finite number >= 0 "
                             "(0: no blend, a jump in phi); give one, or None for the default")


def join(current: DriveSegment, t: float, *, A: float, omega: float, offset: float = 0.0,
         blend: float | None = None) -> DriveSegment:
    """The segment that takes over from ``current`` at time t (s) with amplitude A (rad),
    frequency omega (rad/s) and offset (rad): its phase continues the oscillation's angle,
    and its blend (``blend`` s long; None: BLEND_QUARTERS quarter periods of the new sine)
    makes phi C2 at t.  Equal A, omega and offset: ``current`` itself."""
    A, omega, offset = float(A), float(omega), float(offset)
    _check(A, omega, offset, blend)
    if (A, omega, offset) == (current.A, current.omega, current.offset):
        return current
    phase = math.remainder(current.omega * t + current.phase - omega * t, 2.0 * math.pi)
    T = BLEND_QUARTERS * 0.5 * math.pi / omega if blend is None else float(blend)
    new = DriveSegment(A=A, omega=omega, phase=phase, offset=offset, t0=float(t))
    p_old, pd_old, pdd_old = current.phi(t)
    p_new, pd_new, pdd_new = new.phi(t)
    d0, d1, d2 = p_old - p_new, pd_old - pd_new, pdd_old - pdd_new
    if T == 0.0:
        return new
    bounds = tuple(_bound(d0, d1, d2, T, k) * (1 + 1e-12) for k in (1, 2, 3))
    return DriveSegment(A=A, omega=omega, phase=phase, offset=offset, t0=float(t), blend=T,
                        d0=d0, d1=d1, d2=d2, blend_bounds=bounds)
