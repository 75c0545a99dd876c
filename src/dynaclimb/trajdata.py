"""A trajectory as labelled data: xarray Datasets of its samples and of its events.

:func:`samples_dataset` is :meth:`dynaclimb.trajectory.Trajectory.to_xarray`: dimension
``t`` (s) over the recorded samples (an event's time appears twice, the state just before
and just after it), the generalised coordinates and rates by their names in docs/conventions.md (x, y,
theta, phi, x_dot, y_dot, theta_dot, phi_dot), the CoM (com_x, com_y), the energies and
works, the motor torque, the wall forces per corner (dimension ``corner``) and the contact
mode of each sample.  :func:`events_dataset` is ``Trajectory.events_to_xarray()``:
dimension ``event``, one row per event of the whole run, with the state before and after
it.  The events get their own Dataset because they live on another time axis (events, not
samples) and cover the whole run even when the samples do not.

Every variable carries ``units`` and ``long_name``; both Datasets carry the run's
parameters (``params_toml``, the TOML that ``dynaclimb simulate --out`` writes as
params.toml), ``status``, ``message``, ``engine``, ``dynaclimb_version``, ``format`` and
the run's ``stats`` as JSON, so that a netCDF or zarr file of either stands alone.
"""

from __future__ import annotations

import json
import sys
from typing import TYPE_CHECKING, Any

import numpy as np

from dynaclimb.eventlog import KINDS, EventLog
from dynaclimb.params import dumps_toml
from dynaclimb.model import kinematics as model

if TYPE_CHECKING:  # (not dynaclimb.trajectory, which imports this module: ``traj`` is a Trajectory)
    import xarray

__all__ = ["samples_dataset", "events_dataset", "COORDINATES"]

COORDINATES = (("x", "m", "hinge x (horizontal, 0 at the channel's centre)"),
               ("y", "m", "hinge height"),
               ("theta", "rad", "body angle from the vertical"),
               ("phi", "rad", "pendulum angle relative to the body"))
"""(name, unit, long name) of each generalised coordinate, in the order of q."""
_RATES = tuple((f"{n}_dot", f"{u}/s", f"rate of the {ln}") for n, u, ln in COORDINATES)
_ENERGY = (("kinetic", "kinetic energy"), ("potential", "potential energy"),
           ("motor_work", "motor work since the first sample, impulsive work included"),
           ("friction_work", "work of sliding friction since the first sample (<= 0)"),
           ("impact_loss", "energy dissipated by impacts since the first sample (>= 0)"))


def _json_default(obj: Any) -> Any:
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    return str(obj)


def run_attrs(traj) -> dict[str, str]:
    """The dataset attrs of ``traj``: parameters, status, message, engine, version."""
    from dynaclimb.trajfile import FORMAT

    # the package is loaded before any of its modules; importing it here would be a cycle
    version = sys.modules["dynaclimb"].__version__

    return {"params_toml": dumps_toml(traj.params), "status": str(traj.status),
            "message": traj.message, "engine": str(traj.stats.get("engine", "unknown")),
            "dynaclimb_version": version, "format": FORMAT,
            "stats": json.dumps(traj.stats, default=_json_default)}


def _var(dims: tuple[str, ...], values: np.ndarray, units: str, long_name: str) -> tuple:
    return dims, values, {"units": units, "long_name": long_name}


def samples_dataset(traj) -> xarray.Dataset:
    """The samples of ``traj`` as an xarray Dataset (see the module docstring)."""
    import xarray as xr

    T = ("t",)
    data: dict[str, tuple] = {}
    for j, (name, unit, long_name) in enumerate(COORDINATES):
        data[name] = _var(T, traj.q[:, j], unit, long_name)
    for j, (name, unit, long_name) in enumerate(_RATES):
        data[name] = _var(T, traj.qd[:, j], unit, long_name)
    com = model.com_rows(traj.q, traj.params.robot) if len(traj.t) else np.empty((0, 2))
    data["com_x"] = _var(T, com[:, 0], "m", "centre of mass x")
    data["com_y"] = _var(T, com[:, 1], "m", "centre of mass height")
    for name, long_name in _ENERGY:
        data[name] = _var(T, getattr(traj, name), "J", long_name)
    data["energy"] = _var(T, traj.energy, "J", "total mechanical energy (kinetic + potential)")
    data["tau"] = _var(T, traj.tau, "N m", "motor torque, impulses excluded")
    for j, axis in enumerate("xy"):
        data[f"force_{axis}"] = _var(("t", "corner"), traj.forces[..., j], "N",
                                     f"world-frame wall force {axis} on the corner")
    modes = np.array(traj.modes + [""], dtype=str)[traj.mode] if len(traj.t) else np.array([], dtype=str)
    data["mode"] = T, modes, {"units": "1", "long_name": "contact mode of the sample"}
    coords = {"t": ("t", traj.t, {"units": "s", "long_name": "time (an event's time appears "
                                  "twice: just before and just after it)"}),
              "corner": ("corner", np.array(model.CORNERS), {"long_name": "body corner"})}
    return xr.Dataset(data, coords=coords, attrs=run_attrs(traj))


def _names(names: tuple[str, ...], codes: np.ndarray) -> np.ndarray:
    return np.array([names[c] if c >= 0 else "" for c in codes.tolist()], dtype=str)


def events_dataset(traj) -> xarray.Dataset:
    """The event log of ``traj`` as an xarray Dataset (see the module docstring)."""
    import xarray as xr

    log = EventLog.of(traj.events)
    E = ("event",)
    def text(values: np.ndarray, long_name: str) -> tuple:
        return E, values, {"units": "1", "long_name": long_name}

    data: dict[str, tuple] = {
        "kind": text(_names(KINDS, log.kinds), f"event kind ({', '.join(KINDS)})"),
        "corner": text(_names(model.CORNERS, log.corners), "corner ('' for none)"),
        "wall": text(_names(model.WALLS, log.walls), "wall ('' for none)"),
        "mode_after": text(_names(log.labels, log.mode_after),
                           "contact mode after the event (the status at the end)"),
    }
    for side, q, qd in (("before", log.q_before, log.qd_before), ("after", log.q_after, log.qd_after)):
        for j, (name, unit, long_name) in enumerate(COORDINATES):
            data[f"{name}_{side}"] = _var(E, q[:, j], unit, f"{long_name}, {side} the event")
        for j, (name, unit, long_name) in enumerate(_RATES):
            data[f"{name}_{side}"] = _var(E, qd[:, j], unit, f"{long_name}, {side} the event")
    data["impulse_x"] = _var(E, log.impulse[:, 0], "N s", "world-frame wall impulse x")
    data["impulse_y"] = _var(E, log.impulse[:, 1], "N s", "world-frame wall impulse y")
    data["motor_impulse"] = _var(E, log.motor_impulse, "N m s", "impulsive motor torque I_tau")
    data["energy_loss"] = _var(E, log.rows[:, 23], "J", "energy the impact dissipated")
    coords = {"t": (E, log.t, {"units": "s", "long_name": "event time"})}
    return xr.Dataset(data, coords=coords, attrs=run_attrs(traj))
