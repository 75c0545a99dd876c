"""Summary metrics of a trajectory: leaps, steady state, gait label, motor demands.

Definitions (names as in DESIGN.md):

* leap: one flight from one wall to the other; a leap ends at the first impact on the
  wall opposite the previous impact.
* steady state: the leaps from which the impact-to-impact map repeats with period n
  (n = 1..8 leaps), judged on the mirror-normalised impact state (x, theta, phi and their
  rates sign-flipped at left-wall impacts, which makes the symmetric gait a fixed point).
* dy_leap: CoM height gain per leap, impact to impact, mean over whole steady periods (m).
* theta_trans: theta at the last lift-off before each steady leap, sign-normalised so
  that it is positive when the body leans toward the wall it leaves (rad).
* flight_rise: CoM rise from that lift-off to the next impact (m).
* climb_rate: CoM height gained over the steady periods divided by their duration (m/s).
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
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from dynaclimb.model import kinematics as model
from dynaclimb.trajectory import Event, Status, Trajectory

__all__ = ["Summary", "summarize", "leap_table"]

_MAX_PERIOD = 8


@dataclass(frozen=True)
class Summary:
    """Metrics of one run (SI units); NaN where a quantity is undefined for the gait."""

    status: str
    message: str
    gait: str
    period: int
    leaps: int
    steady_leaps: int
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

    def to_dict(self) -> dict:
        return asdict(self)


def _com_y(q, robot) -> float:
    return float(model.com(np.asarray(q), robot)[1])


def _side(wall: str | None) -> float:
    return 1.0 if wall == "right" else -1.0


def leap_table(traj: Trajectory) -> list[dict]:
    """One row per completed leap: its impacts, lift-off, dy, rise, time, normalised state."""
    robot = traj.params.robot
    omega = traj.params.drive.omega
    d = traj.params.channel.d
    impacts = [e for e in traj.events if e.kind == "impact"]
    leap_impacts: list[Event] = []
    last_wall = None
    for e in impacts:
        if last_wall is not None and e.wall != last_wall:
            leap_impacts.append(e)
        elif last_wall is None:
            leap_impacts.append(e)  # the first landing starts the first leap
        last_wall = e.wall
    rows = []
    for prev, cur in zip(leap_impacts[:-1], leap_impacts[1:]):
        # the last moment the body left a wall: a lift-off, or an impact that rebounds at once
        liftoffs = [e for e in traj.events
                    if e.kind in ("liftoff", "impact", "touchdown") and prev.t <= e.t < cur.t
                    and e.mode_after == "flight"]
        lift = liftoffs[-1] if liftoffs else None
        s = _side(cur.wall)
        q, qd = np.array(cur.q_before), np.array(cur.qd_before)
        # mirror-normalised impact state: the symmetric gait makes it the same every leap
        z = np.array([s * q[0] / d, s * q[2], s * q[3], s * qd[0] / (d * omega), qd[1] / (d * omega),
                      s * qd[2] / omega, s * qd[3] / omega, (cur.t - prev.t) * omega / math.pi])
        y0, y1 = _com_y(prev.q_after, robot), _com_y(cur.q_after, robot)
        rows.append(dict(
            t_start=prev.t, t_end=cur.t, wall=cur.wall, corner=cur.corner, dy=y1 - y0,
            leap_time=cur.t - prev.t,
            theta_trans=(_side(lift.wall) * lift.q_before[2]) if lift else math.nan,
            liftoff_phi=(_side(lift.wall) * lift.q_before[3]) if lift else math.nan,
            flight_rise=(y1 - _com_y(lift.q_before, robot)) if lift else math.nan,
            impact_theta=s * q[2], z=z))
    return rows


def _steady_start(rows: list[dict], tol: float) -> tuple[int, int]:
    """(period n, index of the first steady leap), or (0, len) when none is found."""
    zs = [r["z"] for r in rows]
    for n in range(1, _MAX_PERIOD + 1):
        if len(zs) < 2 * n + 1:
            break
        ok = [float(np.max(np.abs(zs[k] - zs[k - n]))) < tol for k in range(n, len(zs))]
        if not ok[-1] or sum(ok[-n:]) < n:
            continue
        start = len(zs) - 1
        while start - 1 >= n and ok[start - 1 - n]:
            start -= 1
        first = start - n
        if len(zs) - first >= 2 * n:
            return n, first
    return 0, len(zs)


def summarize(traj: Trajectory, *, steady_tol: float = 1e-4, mu_force_floor: float = 0.05
              ) -> Summary:
    """Summary metrics of ``traj`` (see the module docstring for the definitions)."""
    rows = leap_table(traj)
    n, first = _steady_start(rows, steady_tol)
    nan = math.nan
    seen: dict[str, int] = {}
    for e in traj.events:
        if e.kind in ("impact", "touchdown"):
            key = f"{e.corner}@{e.wall}"
            seen[key] = seen.get(key, 0) + 1

    if n:
        whole = ((len(rows) - first) // n) * n
        steady = rows[len(rows) - whole:]
    else:
        steady = []
    t0 = steady[0]["t_start"] if steady else nan
    t1 = steady[-1]["t_end"] if steady else nan

    def mean(key):
        vals = [r[key] for r in steady if not math.isnan(r[key])]
        return float(np.mean(vals)) if vals else nan

    dy = mean("dy")
    climb_rate = float(sum(r["dy"] for r in steady) / (t1 - t0)) if steady else nan

    mu_req = mu_held = mu_imp = tau_peak = power_peak = imp_peak = energy = nan
    sequence: list[str] = []
    if steady:
        span = (traj.t >= t0) & (traj.t <= t1)
        if span.any():
            F = traj.forces[span]
            Fn = np.abs(F[..., 0])
            Ft = np.abs(F[..., 1])
            peak = Fn.max() if Fn.size else 0.0
            mask = Fn > max(mu_force_floor * peak, 1e-12)
            mu_held = float(np.max(Ft[mask] / Fn[mask])) if mask.any() else nan
            mask = Fn > max(1e-9 * peak, 1e-12)
            mu_req = float(np.max(Ft[mask] / Fn[mask])) if mask.any() else nan
            # a corner that leaves the wall while its tangential force is not zero needs
            # F_t / F_n -> infinity just before lift-off: no finite mu holds it to the end
            corner_index = {name: i for i, name in enumerate(model.CORNERS)}
            for e in traj.events:
                if e.kind == "liftoff" and t0 < e.t <= t1:
                    k = int(np.searchsorted(traj.t, e.t, side="left"))  # last stance sample
                    if abs(traj.forces[k, corner_index[e.corner], 1]) > 1e-6 * max(peak, 1e-12):
                        mu_req = math.inf
            tau = traj.tau[span]
            finite = np.isfinite(tau)
            tau_peak = float(np.max(np.abs(tau[finite]))) if finite.any() else nan
            power = tau * traj.qd[span, 3]
            power_peak = float(np.max(np.abs(power[finite]))) if finite.any() else nan
            # whole periods, pre-impact at t0 to pre-impact at t1 (one impulse of each kind;
            # pre-impact samples exist even when the run ends at t1)
            i0 = int(np.searchsorted(traj.t, t0, side="left"))
            i1 = int(np.searchsorted(traj.t, t1, side="left"))
            i0 = max(i0, 0)
            i1 = min(i1, len(traj.t) - 1)
            work = traj.motor_work[i1] - traj.motor_work[i0]
            height = sum(r["dy"] for r in steady)
            energy = float(work / height) if height > 0 else nan
        ev = [e for e in traj.events if t0 < e.t <= t1]
        imp = [e for e in ev if e.kind == "impact"]
        if imp:
            imp_peak = float(max(abs(e.motor_impulse) for e in imp))
            ratios = []
            for e in imp:
                Jn, Jt = abs(e.impulse[0]), abs(e.impulse[1])
                if Jn > 0:
                    ratios.append(Jt / Jn)
            mu_imp = float(max(ratios)) if ratios else nan
            mu_req = float(np.nanmax([mu_req, mu_imp]))
            mu_held = float(np.nanmax([mu_held, mu_imp]))
        period_end = steady[n - 1]["t_end"] if n else t0
        sequence = [f"{e.kind} {e.corner}@{e.wall}" for e in ev
                    if e.t <= period_end and e.kind in ("impact", "touchdown", "liftoff", "stick", "slip")]

    status = traj.status
    if status is Status.FELL:
        gait = "falling"
    elif status is Status.JAMMED:
        gait = "jammed"
    elif status is Status.CHATTERING:
        gait = "chattering"
    elif status is not Status.COMPLETED:
        gait = status.value
    elif not rows:
        gait = "no leaps"
    elif n == 0:
        gait = "irregular"
    else:
        gait = f"period-{n} " + ("climbing" if dy > 0 else "descending")

    return Summary(
        status=status.value, message=traj.message, gait=gait, period=n, leaps=len(rows),
        steady_leaps=len(steady), dy_leap=dy, theta_trans=mean("theta_trans"),
        climb_rate=climb_rate, flight_rise=mean("flight_rise"), leap_time=mean("leap_time"),
        mu_required=mu_req, mu_required_held=mu_held, mu_required_impact=mu_imp,
        tau_peak=tau_peak, power_peak=power_peak,
        motor_impulse_peak=imp_peak, energy_per_metre=energy, liftoff_phi=mean("liftoff_phi"),
        impact_theta=mean("impact_theta"), contact_sequence=sequence, contacts_seen=seen)
