"""Stability maps: the gait, its climb and its Floquet multipliers over a grid of two parameters.

Each design (grid point) is evaluated by :func:`evaluate_design`:

1. simulate ``warmup_leaps`` leaps from the default start (``record=False``) and label
   the gait with :func:`dynaclimb.analysis.metrics.summarize`;
2. for a periodic climbing gait with sticking landings, solve for its fixed point of the
   return map P^n (:mod:`dynaclimb.analysis.limitcycle`) from the simulator's last landing, and
   take the largest |multiplier| of the finite-difference Jacobian.

A design that fails (a physical outcome such as falling, or a numerical failure) is a
result with its reason, never an exception that stops the map.  The map is an
``xarray.Dataset`` with the two parameters as coordinates and units in attributes; it is
saved as netCDF (``scipy`` engine, no extra library).
"""

from __future__ import annotations

import math
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Callable, Sequence

import numpy as np

from dynaclimb.analysis import floquet
from dynaclimb.analysis import limitcycle as lc
from dynaclimb.simulation import check_engine, simulate
from dynaclimb.analysis.metrics import summarize
from dynaclimb.params import ClimberParams, ParameterError, describe_fields, with_overrides

__all__ = ["evaluate_design", "evaluate_design_fast", "stability_map", "GAIT_CODES", "save_map",
           "load_map"]

STEADY_TOL = 1e-4
"""Scaled |P(z) - z| at the warm-up's last landing below which the run counts as settled
(metrics.summarize's default steady_tol)."""

GAIT_CODES = {"period-1 climbing": 1, "period-n climbing": 2, "descending": 3, "falling": 4,
              "jammed": 5, "chattering": 6, "irregular": 7, "other": 8, "error": 9}
"""Integer code of each gait class in the map's ``gait_code`` variable."""

_METRICS = ("dy_leap", "climb_rate", "max_abs_multiplier", "theta_trans", "leap_time",
            "period", "residual")


def _gait_class(gait: str) -> str:
    if gait == "period-1 climbing":
        return gait
    if gait.startswith("period-") and gait.endswith("climbing"):
        return "period-n climbing"
    if gait.endswith("descending"):
        return "descending"
    return gait if gait in GAIT_CODES else "other"


def evaluate_design(params: ClimberParams, *, warmup_leaps: int = 40, engine: str = "auto") -> dict[str, Any]:
    """Gait, climb and stability of one design on ``engine`` (see the module docstring)."""
    out: dict[str, Any] = {k: math.nan for k in _METRICS}
    try:
        traj = simulate(params, leaps=warmup_leaps, record=False, engine=engine)
        s = summarize(traj)
    except Exception as exc:  # a design that breaks the solver is a failed design
        return {**out, "gait": "error", "message": f"{type(exc).__name__}: {exc}"}
    out.update(gait=s.gait, message=s.message, dy_leap=s.dy_leap, climb_rate=s.climb_rate,
               theta_trans=s.theta_trans, leap_time=s.leap_time, period=float(s.period))
    if s.period >= 1 and s.gait.endswith("climbing") and lc.has_section(params):
        try:
            cyc = lc.cycle_of_run(params, traj, s.period, engine=engine)
            out["max_abs_multiplier"] = cyc.max_abs_multiplier
            out["residual"] = cyc.fixed_point.residual
            if not cyc.fixed_point.converged:
                out["message"] = f"Newton: {cyc.fixed_point.message}"
        except (lc.MapError, np.linalg.LinAlgError) as exc:
            out["message"] = f"no fixed point: {exc}"
    return out


def evaluate_design_fast(params: ClimberParams, *, warmup_leaps: int = 40, engine: str = "auto"
                         ) -> dict[str, Any]:
    """:func:`evaluate_design` through the compiled engine where it settles the design.

    Where ``dynaclimb.simulation.compiled`` applies, one compiled call simulates the transient, solves
    for the symmetric period-1 fixed point and differences the map
    (``floquet.steady_and_floquet``); a transient with a state the compiled loop does not
    model is simulated with the handover to the reference first.  A *stable* period-1
    fixed point that the warm-up run has reached (the run completed, and its last leap
    repeats to ``STEADY_TOL`` in the section's scaled units, as metrics.summarize's steady
    test asks) is the gait: its rise per leap is dy_leap, exactly the steady value, and
    theta_trans and the leap time come from one leap on the cycle.  Every other design
    (no stable period-1 cycle: period-n, falling, irregular, ..., or a state the compiled engine
    does not model) is evaluated in full by :func:`evaluate_design`, so its gait label is
    the simulator's.
    """
    from dynaclimb.simulation import compiled as fast

    if engine == "reference" or not fast.applicable(params)[0]:
        return evaluate_design(params, warmup_leaps=warmup_leaps, engine=engine)
    try:
        res = floquet.steady_and_floquet(params, transient_leaps=warmup_leaps)
        if not res.ok and "does not model" in res.message:
            # the transient met a state the compiled loop does not model: simulate it with
            # the handover (the reference only where needed), then settle the cycle
            # from its last sticking landing
            traj = simulate(params, leaps=warmup_leaps, record=False, engine=engine)
            if traj.status.value == "completed":
                land = lc.last_landing(params, traj)
                res = floquet.steady_and_floquet(lc.section_start(params, land.z, land.corner),
                                              transient_leaps=2)
    except Exception:  # the fast attempt failed: the full evaluation decides
        return evaluate_design(params, warmup_leaps=warmup_leaps, engine=engine)
    settled = res.transient == "completed" and res.transient_residual < STEADY_TOL
    if not (res.stable and math.isfinite(res.dy_leap) and settled):
        # a run that falls from the start, or has not settled in its warm-up, gets the
        # simulation's label, whatever cycle Newton finds from its last landing
        return evaluate_design(params, warmup_leaps=warmup_leaps, engine=engine)
    theta_trans, leap_time = lc.cycle_quantities(params, res.z, res.corner, engine=engine)
    dy = float(res.dy_leap)
    return {"dy_leap": dy, "climb_rate": dy / leap_time if leap_time > 0 else math.nan,
            "max_abs_multiplier": res.max_abs_multiplier, "theta_trans": theta_trans,
            "leap_time": leap_time, "period": 1.0, "residual": float(res.residual),
            "gait": "period-1 climbing" if dy > 0 else "period-1 descending",
            "message": "compiled engine: stable period-1 fixed point"}


def _evaluate(args: tuple[ClimberParams, int, bool, str]) -> dict[str, Any]:
    params, warmup, use_fast, engine = args
    if use_fast:
        return evaluate_design_fast(params, warmup_leaps=warmup, engine=engine)
    return evaluate_design(params, warmup_leaps=warmup, engine=engine)


def _unit(name: str) -> str:
    for _, field_name, unit, _, _ in describe_fields():
        if field_name == name:
            return unit
    raise ParameterError(f"unknown parameter {name!r} for a stability map")


def stability_map(params: ClimberParams, x_name: str, x_values: Sequence[float], y_name: str,
                  y_values: Sequence[float], *, workers: int = 1, warmup_leaps: int = 40,
                  progress: Callable[[int, int], None] | None = None, use_fast: bool = True,
                  engine: str = "auto"):
    """Evaluate every (x, y) design and return an ``xarray.Dataset``.

    Parameters
    ----------
    params : ClimberParams
        The base design; ``x_name`` and ``y_name`` (flat names, e.g. "A", "omega") vary.
    workers : int
        Processes to use (1: in this process).
    progress : callable, optional
        Called as ``progress(done, total)`` after each design.
    use_fast : bool
        Settle stable period-1 designs on the compiled engine
        (:func:`evaluate_design_fast`); False evaluates every design in full.
    engine : {"auto", "compiled", "reference"}
        The engine of every simulation and return map (:func:`dynaclimb.simulation.simulate`).
    """
    check_engine(engine)
    import xarray as xr

    ux, uy = _unit(x_name), _unit(y_name)
    xs, ys = np.asarray(x_values, float), np.asarray(y_values, float)
    designs = []
    for y in ys:
        for x in xs:
            designs.append(with_overrides(params, [f"{x_name}={float(x)!r}", f"{y_name}={float(y)!r}"]))
    total = len(designs)
    results: list[dict] = []
    jobs = [(d, warmup_leaps, use_fast, engine) for d in designs]
    if workers <= 1:
        for k, job in enumerate(jobs):
            results.append(_evaluate(job))
            if progress:
                progress(k + 1, total)
    else:
        # chunks of a few dozen designs: a fast design costs milliseconds, so one per task
        # would be mostly inter-process traffic
        chunk = max(1, min(32, total // (8 * workers)))
        with ProcessPoolExecutor(max_workers=workers) as pool:
            for k, r in enumerate(pool.map(_evaluate, jobs, chunksize=chunk)):
                results.append(r)
                if progress:
                    progress(k + 1, total)
    shape = (len(ys), len(xs))
    data = {}
    units = {"dy_leap": "m", "climb_rate": "m/s", "max_abs_multiplier": "1", "theta_trans": "rad",
             "leap_time": "s", "period": "leaps", "residual": "1"}
    for key in _METRICS:
        arr = np.array([r[key] for r in results], float).reshape(shape)
        data[key] = ((y_name, x_name), arr, {"units": units[key]})
    gaits = [r["gait"] for r in results]
    data["gait_code"] = ((y_name, x_name),
                         np.array([GAIT_CODES[_gait_class(g)] for g in gaits]).reshape(shape),
                         {"codes": ", ".join(f"{v}={k}" for k, v in GAIT_CODES.items())})
    data["gait"] = ((y_name, x_name), np.array(gaits, dtype=object).reshape(shape).astype(str))
    data["message"] = ((y_name, x_name),
                       np.array([r["message"] for r in results], dtype=object).reshape(shape).astype(str))
    stable = (data["max_abs_multiplier"][1] < 1.0) & (data["dy_leap"][1] > 0)
    data["stable"] = ((y_name, x_name), stable.astype(np.int8),
                      {"meaning": "1: a periodic climbing gait with max |multiplier| < 1"})
    ds = xr.Dataset(data, coords={x_name: (x_name, xs, {"units": ux}),
                                  y_name: (y_name, ys, {"units": uy})})
    ds.attrs.update(base=params.name, x=x_name, y=y_name, warmup_leaps=warmup_leaps, engine=engine,
                    description="dynaclimb stability map: gait, climb and largest Floquet "
                                "multiplier of the leap-to-leap return map per design")
    return ds


def save_map(ds, path) -> None:
    """Write a map as netCDF (scipy engine: netCDF3, no extra library needed)."""
    ds.to_netcdf(path, engine="scipy")


def load_map(path):
    """Read a map written by :func:`save_map`."""
    import xarray as xr

    with xr.open_dataset(path, engine="scipy") as ds:
        return ds.load()
