"""What the sweep's parallel back-end costs a stability map, against a plain process pool.

The same N x N (A, omega) designs of a preset (``--set`` overrides on it, e.g.
``I_p=6.8445e-5``), evaluated with the stability map's settings
(``stability.map_settings()``) in chunks of 64 designs, three ways on ``--workers`` processes:

- ``process pool``: ``concurrent.futures.ProcessPoolExecutor.map`` over the chunks;
- ``Client.map``: the same chunks as Dask tasks on a fresh ``LocalCluster``, nothing stored
  (the cluster is started before the clock starts);
- ``run_sweep``: ``dynaclimb.sweep.run_sweep`` into a fresh Zarr store, what
  ``dynaclimb stability-map`` runs: creating the store, starting and stopping the cluster,
  and writing each chunk as it finishes, all on the clock;
- ``run_sweep, no writes``: the same with ``store.write_chunk`` replaced by a no-op, which
  shows what the writes cost the workers: the process that writes them shares the cores.

It prints the wall time of each and, for ``run_sweep``, when its first and last chunk landed.

Usage:  .venv/bin/python benchmarks/bench_backend.py [--n 100] [--workers 2] [--set NAME=VALUE ...]
"""

from __future__ import annotations

import argparse
import logging
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

CHUNK = 64


def _chunk(args):
    from dynaclimb.sweep.run import evaluate_chunk

    return evaluate_chunk(*args)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=100)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--preset", default="paper-sim")
    ap.add_argument("--set", dest="sets", action="append", default=[])
    args = ap.parse_args(argv)
    from dynaclimb.params import ParameterError, preset, with_overrides
    from dynaclimb.sweep import space, stability
    from dynaclimb.sweep.run import run_sweep

    try:
        if args.n < 1 or args.workers < 2:
            raise ParameterError(f"--n {args.n} and --workers {args.workers}: need n >= 1, workers >= 2")
        base = with_overrides(preset(args.preset), args.sets)
    except (ParameterError, KeyError) as exc:
        print(f"bench_backend: {exc}", file=sys.stderr)
        return 2
    grid = space.grid([("omega", [float(v) for v in np.linspace(50, 90, args.n)]),
                       ("A", [float(v) for v in np.linspace(0.3, 0.7, args.n)])])
    settings = stability.map_settings()
    jobs = [(base, grid.names, grid.table[a:a + CHUNK], settings) for a in range(0, grid.size, CHUNK)]
    rows = []
    from concurrent.futures import ProcessPoolExecutor

    t0 = time.perf_counter()
    with ProcessPoolExecutor(args.workers) as pool:
        list(pool.map(_chunk, jobs))
    rows.append(("process pool", time.perf_counter() - t0, ""))
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                      dashboard_address=None, silence_logs=logging.ERROR) as cluster, Client(cluster) as c:
        t0 = time.perf_counter()
        c.gather(c.map(_chunk, jobs, pure=False))
        rows.append(("Client.map", time.perf_counter() - t0, "cluster started before the clock"))
    from dynaclimb.sweep import run as sweep_run

    real_write = sweep_run.store.write_chunk
    for name, write in (("run_sweep", real_write), ("run_sweep, no writes", lambda *a, **k: None)):
        marks: list[float] = []
        sweep_run.store.write_chunk = write
        try:
            with tempfile.TemporaryDirectory() as tmp:
                t0 = time.perf_counter()
                run_sweep(base, grid, Path(tmp) / "map.zarr", settings=settings, workers=args.workers,
                          chunk=CHUNK, progress=lambda done, total, failed, m=marks, t=t0:
                          m.append(time.perf_counter() - t))
                rows.append((name, time.perf_counter() - t0,
                             f"store created by {marks[0]:.1f} s, first chunk at {marks[1]:.1f} s, "
                             f"last at {marks[-1]:.1f} s"))
        finally:
            sweep_run.store.write_chunk = real_write
    print(f"{grid.size} designs of {base.name} {' '.join(args.sets)}, {len(jobs)} chunks of {CHUNK}, "
          f"{args.workers} processes")
    print(f"{'back-end':<22}{'wall s':>8}  notes")
    for name, wall, note in rows:
        print(f"{name:<22}{wall:>8.1f}  {note}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
