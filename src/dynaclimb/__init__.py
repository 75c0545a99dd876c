"""dynaclimb: exact hybrid dynamics of the dynamic single-actuator climbing robot.

See ``docs/conventions.md`` for the model's coordinates, signs and names, and the README for the commands.
The names a study needs are here, each loaded from its module on first use, so that
``import dynaclimb`` stays light (numpy and Gymnasium's registry only: no numba, scipy or
matplotlib)::

    import dynaclimb as dc

    p = dc.preset("paper-sim").replace(I_p=2e-5)
    traj = dc.simulate(p, leaps=40)
    s = dc.summarize(traj)
    print(s.gait, s.dy_leap, dc.closed_form(p).dy, dc.paper_figures(p))

``dynaclimb.simulate`` is :func:`dynaclimb.simulation.simulate`, the one entry point of both
engines.  Importing dynaclimb registers its Gymnasium environments (``dynaclimb/Climb-v0``
and one per course kind, :mod:`dynaclimb.control.gym_env`).
"""

from __future__ import annotations

import importlib
from typing import Any

from dynaclimb.control.registration import register_envs as _register_envs
from dynaclimb.params import ClimberParams, ParameterError, preset

__version__ = "0.1.0"

_register_envs()  # gymnasium.make("dynaclimb/Climb-v0") after import dynaclimb (docs/control.md)

_LAZY: dict[str, str] = {
    # parameters
    "PRESETS": "dynaclimb.params", "Robot": "dynaclimb.params", "Channel": "dynaclimb.params",
    "Gravity": "dynaclimb.params", "Drive": "dynaclimb.params", "Contact": "dynaclimb.params",
    "Start": "dynaclimb.params", "Tolerances": "dynaclimb.params",
    "load_toml": "dynaclimb.params", "save_toml": "dynaclimb.params",
    "with_overrides": "dynaclimb.params", "preset_of": "dynaclimb.params",
    # running, and what a run returns
    "simulate": "dynaclimb.simulation", "Trajectory": "dynaclimb.trajectory",
    "Status": "dynaclimb.trajectory", "Event": "dynaclimb.eventlog", "EventLog": "dynaclimb.eventlog",
    # the paper's closed form and numbers
    "closed_form": "dynaclimb.model.analytic", "ClosedForm": "dynaclimb.model.analytic",
    "paper_figures": "dynaclimb.model.analytic",
    # analyses
    "summarize": "dynaclimb.analysis.metrics", "Summary": "dynaclimb.analysis.metrics",
    "leap_table": "dynaclimb.analysis.metrics",
    "limit_cycle": "dynaclimb.analysis.limitcycle", "LimitCycle": "dynaclimb.analysis.limitcycle",
    "steady_and_floquet": "dynaclimb.analysis.floquet",
    "percussion_study": "dynaclimb.analysis.percussion",
    # design studies
    "run_sweep": "dynaclimb.sweep", "DesignSpace": "dynaclimb.sweep",
    "optimize": "dynaclimb.sweep.optimize", "Problem": "dynaclimb.sweep.optimize",
}
"""Public name -> the module that defines it (imported on first use)."""

__all__ = ["ClimberParams", "ParameterError", "preset", *_LAZY, "__version__"]


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'dynaclimb' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
