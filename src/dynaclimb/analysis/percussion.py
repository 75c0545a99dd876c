"""The centre-of-percussion design relation of the paper's section IV.A.

The paper observes that the velocities almost vanish after each impact, "due to the body
being hit inelastically in the center of percussion", that the instantaneous centre of
rotation in flight before the impact is close to "the bottom corner closest to the
wall", and that this gives a relation between the geometry (l_p, L, W, A) and the mass
distribution (m_b, m_p).  This module makes that relation explicit and tests it.

**The relation.**  Freeze the robot at its impact configuration as one rigid body of mass
M, centre of mass G and inertia I_G = M k^2 about G, rotating at rate w about a point B
(the pivot: the bottom corner on the wall being struck).  A single impulse P at the
striking corner C stops it dead (all velocities zero) when P = -M v_G and
(C - G) x P = -I_G w.  With v_G = w z x (G - B) and a x (z x b) = z (a . b) the second
condition is one scalar equation, with no condition on the direction of P:

    (C - G) . (G - B) = k^2.                                             (*)

:func:`percussion_residual` is (C - G) . (G - B) - k^2 at a configuration.  For the paper's
robot (point masses m_b at the hinge H and m_p at the bob, a massless body), with
s = m_p / M, c = C - H, b = B - H and u the pendulum's unit vector, G = H + s l_p u and
k^2 = s (1 - s) l_p^2, so (*) is *linear* in s,

    s* = (c . b) / (l_p (c . u + b . u - l_p)),

and quadratic in l_p.  :func:`mass_ratio_for_percussion` and
:func:`pendulum_length_for_percussion` solve (*) numerically (so they also hold with the
body's own mass and inertia), and the tests check them against these closed forms.

**What the simulation says.**  The robot is not rigid at impact (the pendulum keeps its
prescribed rate), and its flight is not a rotation about B.  :func:`percussion_study`
sweeps the mass ratio at fixed total mass through the full simulation and records the
steady post-impact body rate theta_dot+ (the body "stops dead" when it is 0) beside the
residual (*) at each simulated impact; docs/design-exploration.md reports how close the
two zeros are.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.optimize import brentq

from dynaclimb.analysis import limitcycle as lc
from dynaclimb.model.scene import require_planes
from dynaclimb.model import kinematics as model
from dynaclimb.simulation import check_engine, simulate
from dynaclimb.params import ClimberParams, ParameterError, Robot

__all__ = ["pivot_corner", "percussion_residual", "mass_ratio_for_percussion",
           "pendulum_length_for_percussion", "with_mass_ratio", "percussion_study",
           "zero_crossings"]


def pivot_corner(corner: int) -> int:
    """The other corner on the same side of the body (a top corner's bottom one)."""
    return corner ^ 2


def _rigid_inertia(q: np.ndarray, robot: Robot) -> tuple[np.ndarray, float, float]:
    """(G, M, I_G) of the robot frozen at configuration q."""
    x, y, theta, phi = (float(v) for v in q)
    e = np.array([math.sin(theta), math.cos(theta)])
    psi = theta + phi
    H = np.array([x, y])
    pts = [(robot.m_b, H), (robot.m_p, H + robot.l_p * np.array([math.sin(psi), math.cos(psi)]))]
    if robot.m_body > 0:
        pts.append((robot.m_body, H + robot.body_com * e))
    M = sum(m for m, _ in pts)
    G = sum(m * r for m, r in pts) / M
    I_G = sum(m * float((r - G) @ (r - G)) for m, r in pts) + robot.I_body + robot.I_p
    return G, M, I_G


def percussion_residual(robot: Robot, q: np.ndarray, corner: int,
                        pivot: int | None = None) -> float:
    """(C - G) . (G - B) - k^2 (m^2) at configuration q = (x, y, theta, phi): zero when
    the striking ``corner`` C is the centre of percussion for rotation about ``pivot`` B
    (default: :func:`pivot_corner`).  Positive: C lies beyond the centre of percussion."""
    pivot = pivot_corner(corner) if pivot is None else pivot
    G, M, I_G = _rigid_inertia(q, robot)
    corners = model.corner_positions(np.asarray(q, float), robot)
    C, B = corners[corner], corners[pivot]
    return float((C - G) @ (G - B) - I_G / M)


def _config(theta: float, phi: float) -> np.ndarray:
    return np.array([0.0, 0.0, theta, phi])


def mass_ratio_for_percussion(robot: Robot, theta: float, phi: float, corner: int = 3,
                              pivot: int | None = None) -> float:
    """s = m_p / (m_b + m_p) that puts ``corner`` at the centre of percussion at the
    configuration (theta, phi) (rad), the sum m_b + m_p kept.  NaN if none in (0, 1)."""
    total = robot.m_b + robot.m_p

    def f(s):
        r = replace(robot, m_b=(1 - s) * total, m_p=s * total)
        return percussion_residual(r, _config(theta, phi), corner, pivot)

    lo, hi = 1e-9, 1 - 1e-9
    if f(lo) * f(hi) > 0:
        return math.nan
    return float(brentq(f, lo, hi, xtol=1e-14))


def pendulum_length_for_percussion(robot: Robot, theta: float, phi: float, corner: int = 3,
                                   pivot: int | None = None, l_max: float = 1.0) -> float:
    """The l_p (m) in (0, l_max] nearest the robot's own that puts ``corner`` at the centre
    of percussion at (theta, phi), the masses kept (for point masses (*) is quadratic in
    l_p, with a second, very short root).  NaN if there is none."""
    def f(lp):
        return percussion_residual(replace(robot, l_p=lp), _config(theta, phi), corner, pivot)

    grid = np.linspace(1e-6, l_max, 2001)
    vals = np.array([f(v) for v in grid])
    roots = [float(brentq(f, grid[k], grid[k + 1], xtol=1e-14))
             for k in np.flatnonzero(np.sign(vals[1:]) != np.sign(vals[:-1]))]
    if not roots:
        return math.nan
    return min(roots, key=lambda r: abs(r - robot.l_p))


def with_mass_ratio(params: ClimberParams, s: float) -> ClimberParams:
    """``params`` with m_p / (m_b + m_p) = s at the same m_b + m_p."""
    if not 0 < s < 1:
        raise ParameterError(f"mass ratio s = {s:g} is out of range; allowed: 0 < s < 1")
    total = params.robot.m_b + params.robot.m_p
    return ClimberParams.from_dict({"robot": {"m_b": (1 - s) * total, "m_p": s * total}},
                                   base=params)


def percussion_study(params: ClimberParams, name: str, values, *, leaps: int = 60,
                     engine: str = "auto"):
    """Simulate each value of parameter ``name`` to its steady gait and record, at the
    last sticking landing: the post-impact body rate theta_dot+ (rad/s, the body stops
    dead at 0; mirror-normalised so that the paper's gait has theta_dot+ < 0), the hinge's
    post-impact speed (m/s), the impact configuration and the residual (*) there (m^2),
    and the l_p and mass ratio s that (*) predicts for that configuration.  ``name`` is a
    flat parameter name, or ``"s"`` for the mass ratio m_p / (m_b + m_p) at fixed
    m_b + m_p.  Every run is on ``engine`` ("auto", "compiled" or "reference";
    :func:`dynaclimb.simulation.simulate`), recorded in the attrs.  Returns an
    ``xarray.Dataset`` over the values; runs that do not climb are NaN, with their gait."""
    require_planes(params, "the centre-of-percussion study")
    check_engine(engine)
    import xarray as xr

    from dynaclimb.analysis.metrics import summarize
    from dynaclimb.params import with_overrides

    keys = ("theta_dot_after", "hinge_speed_after", "theta_impact", "phi_impact", "residual",
            "l_p_predicted", "s_predicted", "dy_leap")
    values = np.asarray(values, float)
    data = {k: np.full(len(values), np.nan) for k in keys}
    gaits = []
    for i, v in enumerate(values):
        try:
            p = (with_mass_ratio(params, float(v)) if name == "s"
                 else with_overrides(params, [f"{name}={float(v)!r}"]))
        except ParameterError as exc:
            gaits.append(f"invalid: {exc}")
            continue
        traj = simulate(p, leaps=leaps, record=False, engine=engine)
        summ = summarize(traj)
        gaits.append(summ.gait)
        lands = [e for e in traj.events if lc.is_sticking_landing(e)]
        if not lands or not summ.gait.endswith("climbing"):
            continue
        land = lc.landing_from_trajectory(p, lands[-1])  # mirror-normalised
        e = lands[-1]
        q, qd = np.array(e.q_after), np.array(e.qd_after)
        c = model.CORNERS.index(e.corner)
        data["theta_dot_after"][i] = land.z[1]
        data["hinge_speed_after"][i] = float(np.hypot(qd[0], qd[1]))
        data["theta_impact"][i], data["phi_impact"][i] = land.z[0], q[3] * (1 if e.wall == "right" else -1)
        data["residual"][i] = percussion_residual(p.robot, q, c)
        data["l_p_predicted"][i] = pendulum_length_for_percussion(p.robot, q[2], q[3], c)
        data["s_predicted"][i] = mass_ratio_for_percussion(p.robot, q[2], q[3], c)
        data["dy_leap"][i] = summ.dy_leap
    units = {"theta_dot_after": "rad/s", "hinge_speed_after": "m/s", "theta_impact": "rad",
             "phi_impact": "rad", "residual": "m^2", "l_p_predicted": "m", "s_predicted": "1",
             "dy_leap": "m"}
    ds = xr.Dataset({k: (name, v, {"units": units[k]}) for k, v in data.items()},
                    coords={name: (name, values)})
    ds["gait"] = (name, np.array(gaits, dtype=str))
    ds.attrs.update(base=params.name, parameter=name, engine=engine)
    return ds


def zero_crossings(x: np.ndarray, y: np.ndarray) -> list[float]:
    """Where y changes sign between finite neighbours (linear interpolation)."""
    out = []
    for k in range(len(x) - 1):
        a, b = y[k], y[k + 1]
        if np.isfinite(a) and np.isfinite(b) and a * b < 0:
            out.append(float(x[k] - a * (x[k + 1] - x[k]) / (b - a)))
    return out
