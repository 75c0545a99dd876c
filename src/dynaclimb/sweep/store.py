"""The sweep's results on disk: a Zarr store written chunk by chunk, and read back.

Layout (Zarr format 2, readable by xarray, zarr-python and other Zarr libraries):

* one dimension ``design`` (0 .. N-1, the numbering of :class:`~.space.DesignSpace`),
  chunked by the sweep's chunk size, so that every task writes whole Zarr chunks;
* a coordinate per varied parameter along ``design`` (units in its attributes);
* one float64 variable per metric of :data:`~.evaluate.FLOAT_METRICS`, text variables
  ``gait``, ``status``, ``reason``, ``message`` and ``engine`` (fixed width), ``failed`` (int8) and ``done``
  (int8: 1 once the design's results are written);
* attributes: ``sweep_spec`` (JSON: the base parameters, the space and the evaluation
  settings; a resumed sweep must match it), ``chunk``, and the grid's axes.

A chunk's results are written before its ``done`` flags, so a design marked done is
always complete, whenever the process is killed.  :func:`load` returns the Dataset, and
for a grid unstacks ``design`` into one dimension per parameter.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from dynaclimb.params import ParameterError
from dynaclimb.sweep.evaluate import DESCRIPTIONS, FLOAT_METRICS, TEXT_FIELDS, UNITS
from dynaclimb.sweep.space import DesignSpace

__all__ = ["create", "open_existing", "write_chunk", "done_mask", "load", "TEXT_WIDTH"]

TEXT_WIDTH = {"gait": 48, "status": 24, "reason": 240, "message": 240, "engine": 48}
"""Characters kept of each text field (a longer reason is cut)."""


def _xr():
    import xarray as xr

    return xr


def create(path: Path, space: DesignSpace, spec_json: str, chunk: int, preset: str = "") -> None:
    """Write an empty store for ``space`` (every design not done)."""
    import dask.array as da

    xr = _xr()
    n = space.size
    data: dict[str, Any] = {}
    # NaN and "" are the arrays' fill values: as lazy arrays never computed, only their
    # metadata is written, and every chunk reads as its fill value until a result lands
    # (10,000 designs: 1.0 s instead of 2.7 s)
    for k in FLOAT_METRICS:
        data[k] = ("design", da.full(n, np.nan, chunks=chunk),
                   {"units": UNITS[k], "long_name": DESCRIPTIONS[k]})
    for k in TEXT_FIELDS:
        data[k] = ("design", da.full(n, "", dtype=f"<U{TEXT_WIDTH[k]}", chunks=chunk))
    data["failed"] = ("design", np.zeros(n, np.int8),
                      {"meaning": "1: the simulator gave no physical answer (see reason)"})
    data["done"] = ("design", np.zeros(n, np.int8), {"meaning": "1: results written"})
    coords: dict[str, Any] = {"design": ("design", np.arange(n))}
    for j, (name, unit) in enumerate(zip(space.names, space.units)):
        coords[name] = ("design", space.table[:, j].copy(), {"units": unit})
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(sweep_spec=spec_json, chunk=int(chunk), kind=space.kind, preset=preset,
                    names=json.dumps(list(space.names)),
                    axes=json.dumps([list(a) for a in space.axes]),
                    description="dynaclimb sweep: gait, climb, stability, motor demands and "
                                "the closed form per design")
    encoding = {v: {"chunks": (chunk,)} for v in list(data) + list(coords)}
    ds.to_zarr(path, mode="w-", zarr_format=2, consolidated=True, encoding=encoding, compute=False)


def open_existing(path: Path, spec_json: str, flag: str = "--out") -> int:
    """Check that the store at ``path`` holds this sweep; return its chunk size.  ``flag``:
    the option that named the path, for the error message."""
    xr = _xr()
    try:
        with xr.open_zarr(path, consolidated=True) as ds:
            old, chunk = ds.attrs.get("sweep_spec"), int(ds.attrs.get("chunk", 0))
    except Exception as exc:
        raise ParameterError(f"{flag} {str(path)!r} exists but is not a dynaclimb sweep store "
                             f"({type(exc).__name__}); choose another path") from None
    old_format, new_format = _format_of(old), _format_of(spec_json)
    if old_format != new_format:
        raise ParameterError(f"{flag} {str(path)!r} holds a sweep written in store format "
                             f"{old_format}, and this version writes format {new_format}; "
                             f"use a new {flag} (the old store still loads with store.load)")
    if old != spec_json:
        raise ParameterError(f"{flag} {str(path)!r} holds a different sweep (other preset, "
                             f"parameters, designs or settings); use a new {flag} to start "
                             "afresh, or the same arguments to resume")
    return chunk


def _format_of(spec_json: str | None) -> int | None:
    try:
        return int(json.loads(spec_json or "{}").get("format"))
    except (TypeError, ValueError):
        return None


def done_mask(path: Path) -> np.ndarray:
    """The ``done`` flags of the store (bool per design)."""
    xr = _xr()
    with xr.open_zarr(path, consolidated=True, chunks=None) as ds:
        return ds["done"].values.astype(bool)


def write_chunk(path: Path, start: int, rows: list[dict[str, Any]], failed: list[bool]) -> None:
    """Write the results of designs ``start .. start + len(rows) - 1``, then mark them done.

    Written with zarr directly (the arrays' encodings are plain dtypes, so this is what
    xarray would write) rather than by two ``to_zarr`` region writes, which cost about
    twice as much per chunk in the process that writes while the workers compute."""
    import zarr

    group = zarr.open_group(path, mode="r+", zarr_format=2)
    region = slice(start, start + len(rows))
    for k in FLOAT_METRICS:
        group[k][region] = np.array([r[k] for r in rows], dtype=float)
    for k in TEXT_FIELDS:
        width = TEXT_WIDTH[k]
        group[k][region] = np.array([str(r[k])[:width] for r in rows], dtype=f"<U{width}")
    group["failed"][region] = np.array(failed, dtype=np.int8)
    group["done"][region] = np.ones(len(rows), np.int8)  # last: a design marked done is complete


def load(path: str | Path, *, unstack: bool = True):
    """The sweep at ``path`` as an ``xarray.Dataset`` (in memory).

    With ``unstack`` a grid sweep gets one dimension per parameter instead of ``design``
    (designs not yet done are NaN / empty there).
    """
    xr = _xr()
    # without dask (chunks=None) a 10,000-design store loads in 1.7 s instead of 4.3 s
    with xr.open_zarr(path, consolidated=True, chunks=None) as ds:
        ds = ds.load()
    if unstack and ds.attrs.get("kind") == "grid":
        names = json.loads(ds.attrs["names"])
        axes = json.loads(ds.attrs["axes"])
        shape = tuple(len(a) for a in axes)
        out = xr.Dataset(attrs=ds.attrs)
        for name, axis in zip(names, axes):
            out.coords[name] = (name, np.asarray(axis, float), ds[name].attrs)
        for k, var in ds.data_vars.items():
            out[k] = (tuple(names), var.values.reshape(shape), var.attrs)
        return out
    return ds
