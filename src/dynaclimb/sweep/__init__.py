"""Design sweeps: design spaces, per-design evaluation, Dask execution, a Zarr store.

``dynaclimb sweep`` on the command line; from Python::

    from dynaclimb import params, sweep
    space = sweep.grid([("A", [0.4, 0.5]), ("omega", [60.0, 70.0])])
    summary = sweep.run_sweep(params.preset("paper-sim"), space, "out/s.zarr", workers=2)
    ds = sweep.load("out/s.zarr")          # dims (A, omega) for a grid

See :mod:`.space`, :mod:`.evaluate`, :mod:`.store` and :mod:`.run`.
"""

from dynaclimb.sweep.evaluate import (
    FLOAT_METRICS, TEXT_FIELDS, UNITS, Settings, evaluate_design, evaluate_overrides)
from dynaclimb.sweep.run import SweepSummary, default_chunk, run_sweep, spec_json, summarize_store
from dynaclimb.sweep.space import DesignSpace, grid, parse_axis, parse_bounds, samples
from dynaclimb.sweep.store import load

__all__ = ["DesignSpace", "grid", "samples", "parse_axis", "parse_bounds", "Settings",
           "evaluate_design", "evaluate_overrides", "FLOAT_METRICS", "TEXT_FIELDS", "UNITS",
           "run_sweep", "summarize_store", "SweepSummary", "spec_json", "default_chunk", "load"]
