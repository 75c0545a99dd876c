"""One design of a sweep: its gait, climb, stability, motor demands and closed form.

:func:`evaluate_design` never raises.  Every outcome is a row of :data:`FLOAT_METRICS`
(NaN where undefined) and :data:`TEXT_FIELDS`:

1. simulate ``warmup_leaps`` leaps from the default start, with dense samples (the motor
   torque and power peaks are read from them), and summarise (:mod:`dynaclimb.analysis.metrics`);
2. for a periodic climbing gait with sticking landings (e = 0, mu = inf), find the
   fixed point of the return map P^n from the last sticking landing and take the largest
   |Floquet multiplier| (:func:`dynaclimb.analysis.limitcycle.limit_cycle`);
3. add the paper's closed form, eqs. (9) and (10) (:mod:`dynaclimb.model.analytic`).

A design *fails* when the simulator could not give a physical answer: an exception
(an invalid parameter combination included), a solver error, an inconsistent contact
state, chattering, or the event cap (``events_per_leap`` times the leaps asked for: the
sweep's time limit, counted in events so that it is the same on every machine).
Falling, jamming and leaving the channel are outcomes, not failures.  Every value here
is a deterministic function of the design, so a sweep gives the same numbers bit for bit
whatever its workers or chunks.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from dynaclimb.model import analytic
from dynaclimb.analysis import limitcycle as lc
from dynaclimb.simulation import check_engine, simulate
from dynaclimb.analysis.metrics import summarize
from dynaclimb.params import ClimberParams, with_overrides

__all__ = ["Settings", "FLOAT_METRICS", "TEXT_FIELDS", "UNITS", "evaluate_design",
           "evaluate_overrides"]

FLOAT_METRICS = ("dy_leap", "climb_rate", "theta_trans", "max_abs_multiplier", "tau_peak",
                 "power_peak", "energy_per_metre", "dy_closed_form", "theta_trans_closed_form",
                 "leap_time", "period", "leaps", "residual")
"""Numeric results of a design (float64; NaN where undefined)."""

TEXT_FIELDS = ("gait", "status", "reason")
"""Text results: the gait label, the simulator status (or 'error') and, for a failed
design, why (empty otherwise)."""

UNITS = {"dy_leap": "m", "climb_rate": "m/s", "theta_trans": "rad", "max_abs_multiplier": "1",
         "tau_peak": "N m", "power_peak": "W", "energy_per_metre": "J/m", "dy_closed_form": "m",
         "theta_trans_closed_form": "rad", "leap_time": "s", "period": "leaps",
         "leaps": "leaps", "residual": "1"}

DESCRIPTIONS = {
    "dy_leap": "steady CoM height gain per leap",
    "climb_rate": "steady mean vertical CoM speed",
    "theta_trans": "steady theta at lift-off (the transition angle)",
    "max_abs_multiplier": "largest |Floquet multiplier| of the return map P^period",
    "tau_peak": "largest |motor torque| in steady climbing, impulses excluded",
    "power_peak": "largest |motor power| in steady climbing",
    "energy_per_metre": "net motor work per metre climbed",
    "dy_closed_form": "the paper's eq. (9) leap height",
    "theta_trans_closed_form": "the paper's eq. (10) transition angle",
    "leap_time": "steady mean time per leap",
    "period": "gait period in leaps (0: irregular)",
    "leaps": "leaps simulated",
    "residual": "Newton residual of the fixed point (scaled)",
}

_FAILED_STATUSES = {"error", "solver_error", "inconsistent", "chattering", "max_events"}


@dataclass(frozen=True)
class Settings:
    """How each design is evaluated.

    warmup_leaps : leaps simulated before the steady state is read (>= 4).
    floquet : also find the limit cycle and its multipliers.
    events_per_leap : event cap per leap asked for (the per-design time limit).
    engine : the engine of every simulation and return map ("auto", "compiled" or
        "reference"; :func:`dynaclimb.simulation.simulate`).
    """

    warmup_leaps: int = 40
    floquet: bool = True
    events_per_leap: float = 50.0
    engine: str = "auto"

    def __post_init__(self) -> None:
        check_engine(self.engine)

    def to_dict(self) -> dict:
        return asdict(self)


def _empty() -> dict[str, Any]:
    out: dict[str, Any] = {k: math.nan for k in FLOAT_METRICS}
    out.update(gait="error", status="error", reason="")
    return out


def evaluate_design(params: ClimberParams, settings: Settings = Settings()) -> dict[str, Any]:
    """Evaluate one design (see the module docstring); never raises."""
    out = _empty()
    try:
        cf = analytic.closed_form(params)
        out["dy_closed_form"], out["theta_trans_closed_form"] = float(cf.dy), float(cf.theta_trans)
    except (ValueError, ZeroDivisionError, OverflowError):
        pass  # the closed form has no answer here (e.g. eq. 10 outside its range)
    try:
        cap = max(10.0, settings.events_per_leap * settings.warmup_leaps)
        p = ClimberParams.from_dict(
            {"tolerances": {"max_events": min(cap, params.tolerances.max_events)}}, base=params)
        traj = simulate(p, leaps=settings.warmup_leaps, record=True, engine=settings.engine)
        s = summarize(traj)
    except Exception as exc:  # an invalid design or a failure inside the simulator
        out["reason"] = f"{type(exc).__name__}: {exc}"
        return out
    out.update(gait=s.gait, status=s.status, dy_leap=s.dy_leap, climb_rate=s.climb_rate,
               theta_trans=s.theta_trans, tau_peak=s.tau_peak, power_peak=s.power_peak,
               energy_per_metre=s.energy_per_metre, leap_time=s.leap_time,
               period=float(s.period), leaps=float(s.leaps))
    if s.status in _FAILED_STATUSES:
        why = "event cap reached (the per-design limit)" if s.status == "max_events" else s.status
        out["reason"] = f"{why}: {s.message}"
        return out
    if settings.floquet and s.period >= 1 and s.gait.endswith("climbing") and lc.has_section(params):
        try:
            cyc = lc.cycle_of_run(params, traj, s.period, engine=settings.engine)
            out["residual"] = cyc.fixed_point.residual
            if cyc.fixed_point.converged:
                out["max_abs_multiplier"] = cyc.max_abs_multiplier
        except (lc.MapError, np.linalg.LinAlgError):
            pass  # no fixed point near the simulated gait: the multiplier stays NaN
    return out


def evaluate_overrides(base: ClimberParams, overrides: list[str],
                       settings: Settings = Settings()) -> dict[str, Any]:
    """:func:`evaluate_design` of ``base`` with ``--set`` style overrides; an invalid
    combination is a failed design with the parameter error as its reason."""
    try:
        params = with_overrides(base, overrides)
    except Exception as exc:
        out = _empty()
        out["reason"] = f"{type(exc).__name__}: {exc}"
        return out
    return evaluate_design(params, settings)


def is_failed(row: dict[str, Any]) -> bool:
    """Did this design fail (as opposed to giving a physical outcome)?"""
    return row["status"] in _FAILED_STATUSES
