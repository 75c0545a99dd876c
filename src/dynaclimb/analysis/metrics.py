"""Summary metrics of a trajectory: leaps, steady state, gait label, motor demands.

Definitions (names as in docs/conventions.md):

* leap: one flight from one wall to the other; a leap ends at the first impact on the
  wall opposite the previous impact (the body's impacts: the pendulum's, where it
  collides, are no leap's).
* steady state: the leaps from which the impact-to-impact map repeats with period n
  (n = 1..8 leaps), judged on the mirror-normalised impact state (x, theta, phi and their
  rates sign-flipped at left-wall impacts, which makes the symmetric gait a fixed point).
* dy_leap: the climb per leap of the steady gait, impact to impact: for a period-n gait
  the CoM height gained over one period divided by n (m), read on the last whole steady
  period, the one nearest the converged gait.  The transient still decays through the
  steady leaps (by the largest |Floquet multiplier| per leap; steady means repeating to
  ``steady_tol`` only), so a mean over all of them would keep some of it (85 nm of
  paper-sim's 5.3 mm after 40 leaps).  ``dy_leap_error`` estimates how far the
  estimate is from converged (m), from how the climb per period still changes over the
  last three periods (a geometric tail; :func:`_tail_error`): 2.0e-9 m for paper-sim after
  40 leaps (it is 5.9e-10 m from the fixed point), 1.28e-7 m for paper-experiment's
  period-2 gait (1.28e-7 m).
* theta_trans: theta at the last lift-off before each leap of that last period,
  sign-normalised so that it is positive when the body leans toward the wall it leaves,
  mean over the period (rad).  flight_rise, leap_time, liftoff_phi and impact_theta are
  the period's means too.
* flight_rise: CoM rise from that lift-off to the next impact (m).
* climb_rate: CoM height gained over the last whole steady period divided by its
  duration (m/s).
* mu_required: largest |F_t / F_n| of the wall force over steady stances and of the wall
  impulse at steady impacts: the friction the no-slip gait silently assumes.  It is inf
  when a corner lifts off with a tangential force left (F_n -> 0 while F_t does not), as
  the paper's robot does; then ``mu_required_held`` gives the ratio over the part of each
  stance where F_n exceeds ``mu_force_floor`` (5 %) of its peak, and
  ``mu_required_impact`` the impulses' ratio alone.
* tau_peak, power_peak: max |tau| and max |tau phi_dot| over steady samples (impulsive
  torques excluded; see motor_impulse_peak) (N m, W).
* energy_per_metre: net motor work, impulsive work included, over the steady periods
  divided by the height gained (J/m).
* environment: the environment's name ("parallel planes" without one).
* pendulum_crossing: how far and how long the pendulum passed through the walls and pegs
  (:func:`dynaclimb.analysis.crossing.pendulum_crossing`, as a dict), None without samples.
* sampled_leaps: the steady leaps whose dense samples mu_required, mu_required_held,
  tau_peak, power_peak and energy_per_metre are taken over: all of them for a fully
  recorded run, the whole steady periods among the recorded leaps of a run that kept
  the samples of its last leaps only (``simulate(record=K)``), 0 without samples.  The
  impulse ratios of mu_required are taken over every steady impact either way.

Both functions make one pass over the event log's columns and one over the samples
(linear in their numbers, bar binary searches in sorted times); they need the events in
time order, as every simulator writes them.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from dynaclimb.analysis.crossing import PLANES, pendulum_crossing
from dynaclimb.eventlog import KINDS, EventLog
from dynaclimb.model import kinematics as model
from dynaclimb.trajectory import Status, Trajectory

if TYPE_CHECKING:
    import pandas

__all__ = ["Summary", "summarize", "leap_table", "LEAP_UNITS", "Z_COLUMNS"]

_MAX_PERIOD = 8
_IMPACT = KINDS.index("impact")
_LIFTOFF = KINDS.index("liftoff")
_RIGHT = model.WALLS.index("right")
_PENDULUM = model.BODY_FEATURES.index("bob")
_SEQUENCE_KINDS = ("impact", "touchdown", "liftoff", "stick", "slip")


@dataclass(frozen=True)
class Summary:
    """Metrics of one run (SI units); NaN where a quantity is undefined for the gait.

    ``dy_leap`` is the climb per leap of the steady gait (a period-n gait's climb over one
    period divided by n), read on the run's last whole steady period; ``dy_leap_error`` an
    estimate of how far it is from the converged gait's (m).  See the module docstring for
    every field.
    """

    status: str
    message: str
    gait: str
    period: int
    leaps: int
    steady_leaps: int
    sampled_leaps: int
    dy_leap: float
    theta_trans: float
    climb_rate: float
    flight_rise: float
    leap_time: float
    mu_required: float
    mu_required_held: float
    mu_required_impact: float
    tau_peak: float
    power_peak: float
    motor_impulse_peak: float
    energy_per_metre: float
    liftoff_phi: float
    impact_theta: float
    contact_sequence: list[str] = field(default_factory=list)
    contacts_seen: dict[str, int] = field(default_factory=dict)
    dy_leap_error: float = math.nan
    environment: str = PLANES
    pendulum_crossing: dict | None = None

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class _Leaps:
    """The leap table as columns, one entry per completed leap (see :func:`leap_table`)."""

    t_start: np.ndarray
    t_end: np.ndarray
    wall: np.ndarray      # wall codes of the leap's closing impact
    corner: np.ndarray    # corner codes of that impact
    dy: np.ndarray
    leap_time: np.ndarray
    theta_trans: np.ndarray
    liftoff_phi: np.ndarray
    flight_rise: np.ndarray
    impact_theta: np.ndarray
    z: np.ndarray         # (m, 8) mirror-normalised impact states

    def __len__(self) -> int:
        return len(self.t_start)


def _side(walls: np.ndarray) -> np.ndarray:
    """+1 for the right wall, -1 for the left one (and for none)."""
    return np.where(walls == _RIGHT, 1.0, -1.0)


def _name(names: tuple[str, ...], code: int) -> str | None:
    return names[code] if code >= 0 else None


def _time_ordered(log: EventLog) -> np.ndarray:
    t = log.t
    back = np.flatnonzero(np.diff(t) < 0)
    if back.size:
        k = int(back[0]) + 1
        raise ValueError(f"event {k} at t={t[k]!r} s comes before event {k - 1} at "
                         f"t={t[k - 1]!r} s: the metrics need the event log in time order")
    return t


def _heights(params, q: np.ndarray) -> np.ndarray:
    """The CoM's heights against gravity (m) at the rows of q: y, or along
    (-sin delta, cos delta) when gravity.direction = delta tips gravity."""
    com = model.com_rows(q, params.robot)
    delta = params.gravity.direction
    if delta == 0.0:
        return com[:, 1]
    return math.cos(delta) * com[:, 1] - math.sin(delta) * com[:, 0]


def _leaps(traj: Trajectory, log: EventLog) -> _Leaps:
    omega = traj.params.drive.omega
    d = traj.params.channel.d
    t = _time_ordered(log)
    walls, kinds = log.walls, log.kinds
    # a leap is the body's: the pendulum's impacts (environment.pendulum_collides) are none
    impacts = np.flatnonzero((kinds == _IMPACT) & (log.corners < _PENDULUM))
    # the first landing starts the first leap; a leap ends at the first impact on the
    # wall opposite the previous impact
    opens = np.ones(len(impacts), dtype=bool)
    opens[1:] = walls[impacts[1:]] != walls[impacts[:-1]]
    ends = impacts[opens]
    prev, cur = ends[:-1], ends[1:]
    # the last moment the body left a wall before each leap's impact: the last event into
    # flight (a lift-off, or an impact that rebounds at once) with prev.t <= t < cur.t
    into_flight = log.kind_is("liftoff", "impact", "touchdown") & log.mode_after_is("flight")
    last = np.maximum.accumulate(np.where(into_flight, np.arange(len(log)), -1))
    lo = np.searchsorted(t, t[prev], side="left")
    hi = np.searchsorted(t, t[cur], side="left")
    lift = last[np.maximum(hi - 1, 0)]
    has = (hi > lo) & (lift >= lo)
    lift = np.where(has, lift, 0)

    s = _side(walls[cur])
    q, qd = log.q_before[cur], log.qd_before[cur]
    t_start, t_end = t[prev], t[cur]
    # mirror-normalised impact state: the symmetric gait makes it the same every leap
    z = np.stack([s * q[:, 0] / d, s * q[:, 2], s * q[:, 3], s * qd[:, 0] / (d * omega),
                  qd[:, 1] / (d * omega), s * qd[:, 2] / omega, s * qd[:, 3] / omega,
                  (t_end - t_start) * omega / math.pi], axis=1).reshape(-1, 8)
    y = _heights(traj.params, log.q_after[ends])
    y0, y1 = y[:-1], y[1:]
    ls = _side(walls[lift])
    q_lift = log.q_before[lift]
    y_lift = _heights(traj.params, q_lift)
    nan = np.full(len(cur), math.nan)
    return _Leaps(t_start=t_start, t_end=t_end, wall=walls[cur], corner=log.corners[cur],
                  dy=y1 - y0, leap_time=t_end - t_start,
                  theta_trans=np.where(has, ls * q_lift[:, 2], nan),
                  liftoff_phi=np.where(has, ls * q_lift[:, 3], nan),
                  flight_rise=np.where(has, y1 - y_lift, nan),
                  impact_theta=s * q[:, 2], z=z)


LEAP_UNITS = {"t_start": "s", "t_end": "s", "wall": "", "corner": "", "dy": "m", "leap_time": "s",
              "theta_trans": "rad", "liftoff_phi": "rad", "flight_rise": "m", "impact_theta": "rad",
              "z_x": "1", "z_theta": "rad", "z_phi": "rad", "z_x_dot": "1", "z_y_dot": "1",
              "z_theta_dot": "1", "z_phi_dot": "1", "z_time": "1"}
"""The columns of :func:`leap_table` and their units."""
Z_COLUMNS = ("z_x", "z_theta", "z_phi", "z_x_dot", "z_y_dot", "z_theta_dot", "z_phi_dot", "z_time")
"""The mirror-normalised impact state of a leap, in the order the steady-state test reads it."""


def leap_table(traj: Trajectory) -> pandas.DataFrame:
    """One row per completed leap, in time order (index 0, 1, ...), as a pandas DataFrame.

    A DataFrame rather than an xarray Dataset: the table is one-dimensional (leaps) and of
    mixed types (the wall and corner names beside floats), which is what a DataFrame is
    for; slice it with ``.iloc``, read a column as ``table["dy"]``.

    Columns (units in :data:`LEAP_UNITS`, also in ``table.attrs["units"]``):
    t_start, t_end (s): the impacts that open and close the leap; wall, corner: where it
    closes; dy (m): CoM height gain, impact to impact; leap_time (s); theta_trans,
    liftoff_phi (rad): theta and phi at the last lift-off, sign-normalised; flight_rise (m):
    CoM rise from that lift-off to the closing impact (NaN without a lift-off);
    impact_theta (rad); z_x .. z_time: the mirror-normalised impact state (x/d, theta, phi,
    x_dot/(d omega), y_dot/(d omega), theta_dot/omega, phi_dot/omega, leap_time omega/pi).
    """
    import pandas as pd

    L = _leaps(traj, EventLog.of(traj.events))
    table = pd.DataFrame({
        "t_start": L.t_start, "t_end": L.t_end,
        "wall": pd.Series([_name(model.WALLS, w) for w in L.wall.tolist()], dtype=object),
        "corner": pd.Series([_name(model.BODY_FEATURES, c) for c in L.corner.tolist()], dtype=object),
        "dy": L.dy, "leap_time": L.leap_time, "theta_trans": L.theta_trans,
        "liftoff_phi": L.liftoff_phi, "flight_rise": L.flight_rise, "impact_theta": L.impact_theta,
        **{name: L.z[:, j] for j, name in enumerate(Z_COLUMNS)}})
    table.attrs["units"] = dict(LEAP_UNITS)
    return table


def _steady_start(z: np.ndarray, tol: float) -> tuple[int, int]:
    """(period n, index of the first steady leap), or (0, len) when none is found."""
    m = len(z)
    for n in range(1, _MAX_PERIOD + 1):
        if m < 2 * n + 1:
            break
        # ok[j]: leap j + n repeats leap j
        ok = np.max(np.abs(z[n:] - z[:-n]), axis=1) < tol
        if not ok[-n:].all():
            continue
        bad = np.flatnonzero(~ok)
        start = n + (int(bad[-1]) + 1 if bad.size else 0)
        first = start - n
        if m - first >= 2 * n:
            return n, first
    return 0, m


def _contacts_seen(log: EventLog) -> dict[str, int]:
    """How often each corner@wall pair closed (impacts and touchdowns), in order of first closing."""
    k = np.flatnonzero(log.kind_is("impact", "touchdown"))
    if not k.size:
        return {}
    pair = (log.corners[k] + 1) * 3 + (log.walls[k] + 1)
    codes, first, counts = np.unique(pair, return_index=True, return_counts=True)
    seen = {}
    for j in np.argsort(first, kind="stable"):
        c, w = divmod(int(codes[j]), 3)
        seen[f"{_name(model.BODY_FEATURES, c - 1)}@{_name(model.WALLS, w - 1)}"] = int(counts[j])
    return seen


def _no_demands() -> dict[str, float]:
    return dict(mu_req=math.nan, mu_held=math.nan, tau_peak=math.nan, power_peak=math.nan,
                energy=math.nan)


def _sample_demands(traj: Trajectory, log: EventLog, t0: float, t1: float, height: float,
                    mu_force_floor: float) -> dict[str, float] | None:
    """mu_required (from the forces), mu_required_held, tau_peak, power_peak and
    energy_per_metre over the samples of [t0, t1], whole steady periods that gain ``height``;
    None when no sample lies there."""
    nan = math.nan
    out = _no_demands()
    span = (traj.t >= t0) & (traj.t <= t1)
    if not span.any():
        return None
    F = traj.forces[span]
    Fn = np.abs(F[..., 0])
    Ft = np.abs(F[..., 1])
    peak = Fn.max() if Fn.size else 0.0
    mask = Fn > max(mu_force_floor * peak, 1e-12)
    out["mu_held"] = float(np.max(Ft[mask] / Fn[mask])) if mask.any() else nan
    mask = Fn > max(1e-9 * peak, 1e-12)
    out["mu_req"] = float(np.max(Ft[mask] / Fn[mask])) if mask.any() else nan
    # a corner that leaves the wall while its tangential force is not zero needs
    # F_t / F_n -> infinity just before lift-off: no finite mu holds it to the end
    # (a corner's: the samples hold the corners' forces only)
    lifts = np.flatnonzero((log.kinds == _LIFTOFF) & (log.t > t0) & (log.t <= t1)
                           & (log.corners >= 0) & (log.corners < len(model.CORNERS)))
    k = np.searchsorted(traj.t, log.t[lifts], side="left")  # the last stance sample
    if np.any(np.abs(traj.forces[k, log.corners[lifts], 1]) > 1e-6 * max(peak, 1e-12)):
        out["mu_req"] = math.inf
    tau = traj.tau[span]
    finite = np.isfinite(tau)
    out["tau_peak"] = float(np.max(np.abs(tau[finite]))) if finite.any() else nan
    power = tau * traj.qd[span, 3]
    out["power_peak"] = float(np.max(np.abs(power[finite]))) if finite.any() else nan
    # whole periods, pre-impact at t0 to pre-impact at t1 (one impulse of each kind;
    # pre-impact samples exist even when the run ends at t1)
    i0 = max(int(np.searchsorted(traj.t, t0, side="left")), 0)
    i1 = min(int(np.searchsorted(traj.t, t1, side="left")), len(traj.t) - 1)
    work = traj.motor_work[i1] - traj.motor_work[i0]
    out["energy"] = float(work / height) if height > 0 else nan
    return out


def _steady_rows(L: _Leaps, n: int, first: int, recorded_from: float | None) -> tuple[slice, slice]:
    """The steady leaps (whole periods ending at the last leap) and those of them whose
    samples were kept: leaps that start after ``recorded_from`` (all if None)."""
    m = len(L)
    if not n:
        return slice(m, m), slice(m, m)
    whole = ((m - first) // n) * n
    if recorded_from is None:
        return slice(m - whole, m), slice(m - whole, m)
    kept = m - int(np.searchsorted(L.t_start, recorded_from, side="right"))
    kept = (min(kept, whole) // n) * n
    return slice(m - whole, m), slice(m - kept, m)


def _gait(status: Status, leaps: int, n: int, dy: float) -> str:
    if status is Status.FELL:
        return "falling"
    if status is Status.JAMMED:
        return "jammed"
    if status is Status.CHATTERING:
        return "chattering"
    if status is not Status.COMPLETED:
        return status.value
    if not leaps:
        return "no leaps"
    if n == 0:
        return "irregular"
    return f"period-{n} " + ("climbing" if dy > 0 else "descending")


def _tail_error(dy: np.ndarray, n: int) -> float:
    """How far the last period's climb per leap is from the converged gait's (m), from the
    climbs ``dy`` of the steady leaps (whole periods of ``n``, the last one last).

    The transient decays geometrically, so the climbs of successive periods approach the
    limit by a ratio r per period: the last one is c1 - c0 times r / (1 - r) away, r the
    ratio of the last two changes (taken at least 1 / 2, as a complex pair of multipliers
    makes the changes alternate).  With two periods only the last change is given; inf
    when the changes do not shrink; the change itself once it is rounding (1e-12).
    """
    c = [sum(dy[k:k + n].tolist()) for k in range(0, len(dy), n)]
    d1 = abs(c[-1] - c[-2])
    if len(c) < 3 or d1 <= 1e-12 * abs(c[-1]):
        return d1 / n
    d0 = abs(c[-2] - c[-3])
    r = max(d1 / d0, 0.5) if d0 > 0 else math.inf
    return d1 * r / (1.0 - r) / n if r < 1.0 else math.inf


def summarize(traj: Trajectory, *, steady_tol: float = 1e-4, mu_force_floor: float = 0.05
              ) -> Summary:
    """Summary metrics of ``traj`` (see the module docstring for the definitions)."""
    log = EventLog.of(traj.events)
    L = _leaps(traj, log)
    n, first = _steady_start(L.z, steady_tol)
    steady, sampled = _steady_rows(L, n, first, traj.stats.get("recorded_from"))
    nan = math.nan
    t0 = float(L.t_start[steady.start]) if steady.stop > steady.start else nan
    t1 = float(L.t_end[steady.stop - 1]) if steady.stop > steady.start else nan

    # the gait is read on the last whole period, the one nearest the converged gait (the
    # transient decays through the steady leaps: a mean over them all keeps some of it)
    last = slice(steady.stop - n, steady.stop) if steady.stop > steady.start else steady

    def mean(col: np.ndarray) -> float:
        vals = col[last]
        vals = vals[~np.isnan(vals)]
        return float(np.mean(vals)) if vals.size else nan

    steady_dy = L.dy[steady].tolist()
    # Python's sum, as the definitions (docs/conventions.md) add the leaps one after the other
    climb = sum(L.dy[last].tolist())
    dy = climb / n if n else nan
    error = _tail_error(L.dy[steady], n) if steady_dy else nan
    climb_rate = (float(climb / (L.t_end[last.stop - 1] - L.t_start[last.start]))
                  if steady_dy else nan)

    demand = _no_demands()
    mu_imp = imp_peak = nan
    sequence: list[str] = []
    sampled_leaps = 0
    if steady_dy:
        if sampled.stop > sampled.start:
            found = _sample_demands(traj, log, float(L.t_start[sampled.start]),
                                    float(L.t_end[sampled.stop - 1]),
                                    sum(L.dy[sampled].tolist()), mu_force_floor)
            if found is not None:
                demand, sampled_leaps = found, sampled.stop - sampled.start
        t = log.t
        a, b = np.searchsorted(t, [t0, t1], side="right")  # the events of (t0, t1]
        imp = a + np.flatnonzero(log.kinds[a:b] == _IMPACT)
        if imp.size:
            imp_peak = float(np.max(np.abs(log.motor_impulse[imp])))
            J = np.abs(log.impulse[imp])
            pushed = J[:, 0] > 0
            mu_imp = float(np.max(J[pushed, 1] / J[pushed, 0])) if pushed.any() else nan
            demand["mu_req"] = float(np.nanmax([demand["mu_req"], mu_imp]))
            demand["mu_held"] = float(np.nanmax([demand["mu_held"], mu_imp]))
        period_end = float(L.t_end[steady.start + n - 1])
        c = int(np.searchsorted(t, period_end, side="right"))
        sequence = [f"{e.kind} {e.corner}@{e.wall}" for e in log[a:max(a, c)]
                    if e.kind in _SEQUENCE_KINDS]

    return Summary(
        status=traj.status.value, message=traj.message, gait=_gait(traj.status, len(L), n, dy),
        period=n, leaps=len(L), steady_leaps=len(steady_dy), sampled_leaps=sampled_leaps,
        dy_leap=dy, theta_trans=mean(L.theta_trans), climb_rate=climb_rate,
        flight_rise=mean(L.flight_rise), leap_time=mean(L.leap_time), mu_required=demand["mu_req"],
        mu_required_held=demand["mu_held"], mu_required_impact=mu_imp, tau_peak=demand["tau_peak"],
        power_peak=demand["power_peak"], motor_impulse_peak=imp_peak,
        energy_per_metre=demand["energy"], liftoff_phi=mean(L.liftoff_phi),
        impact_theta=mean(L.impact_theta), contact_sequence=sequence, contacts_seen=_contacts_seen(log),
        dy_leap_error=error,
        environment=env.name if (env := traj.params.environment) is not None else PLANES,
        pendulum_crossing=pendulum_crossing(traj).to_dict() if len(traj.t) else None)
