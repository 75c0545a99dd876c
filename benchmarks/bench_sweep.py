"""Designs per second of an (A, omega) sweep: local processes vs the Dask distributed path.

For an N x N grid over A in [0.3, 0.7] rad and omega in [50, 90] rad/s around paper-sim,
every design is evaluated exactly as ``dynaclimb sweep`` does (steady state, limit cycle
and Floquet multipliers, motor peaks, closed form; :func:`dynaclimb.sweep.evaluate_design`):

* ``serial``: one process, a sample of the designs (the cost of a design alone);
* ``local pool``: ``concurrent.futures.ProcessPoolExecutor`` with ``--workers`` processes,
  the whole grid, results kept in memory (no store): the local baseline;
* ``distributed``: :func:`dynaclimb.sweep.run_sweep` on a fresh ``distributed.LocalCluster``
  of ``--workers`` processes, the whole grid, written chunk by chunk to a Zarr store,
  cluster start-up included.

The overhead of the distributed path is its wall time over the pool's, minus one.

    .venv/bin/python benchmarks/bench_sweep.py            # 50 x 50, 2 workers
    .venv/bin/python benchmarks/bench_sweep.py --n 20 --workers 2
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from dynaclimb import params, sweep


def _one(args):
    base, overrides, settings = args
    return sweep.evaluate_overrides(base, overrides, settings)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=50, help="grid points per axis")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--warmup", type=int, default=40, help="leaps per design")
    ap.add_argument("--serial", type=int, default=40, help="designs timed in one process")
    args = ap.parse_args()

    base = params.preset("paper-sim")
    space = sweep.grid([("A", list(np.linspace(0.3, 0.7, args.n))),
                        ("omega", list(np.linspace(50.0, 90.0, args.n)))])
    settings = sweep.Settings(warmup_leaps=args.warmup)
    jobs = [(base, space.overrides(i), settings) for i in range(space.size)]
    rows = []

    # serial: a spread-out sample of the grid (first call outside the timing: imports, JIT)
    _one(jobs[0])
    pick = np.linspace(0, space.size - 1, min(args.serial, space.size)).astype(int)
    t0 = time.perf_counter()
    for i in pick:
        _one(jobs[i])
    t_serial = (time.perf_counter() - t0) / len(pick)
    rows.append(("serial (1 process, sample)", len(pick), t_serial * len(pick), 1 / t_serial))

    t0 = time.perf_counter()
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        pooled = list(pool.map(_one, jobs, chunksize=max(1, space.size // (8 * args.workers))))
    t_pool = time.perf_counter() - t0
    rows.append((f"local pool ({args.workers} processes)", space.size, t_pool, space.size / t_pool))

    tmp = Path(tempfile.mkdtemp(prefix="bench_sweep_"))
    try:
        t0 = time.perf_counter()
        summary = sweep.run_sweep(base, space, tmp / "s.zarr", settings=settings,
                                  workers=args.workers)
        t_dist = time.perf_counter() - t0
        ds = sweep.load(tmp / "s.zarr", unstack=False)
        same = all(np.array_equal(ds["dy_leap"].values[i], pooled[i]["dy_leap"], equal_nan=True)
                   for i in range(space.size))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    rows.append((f"distributed ({args.workers} workers, Zarr)", space.size, t_dist,
                 space.size / t_dist))

    print(f"(A, omega) grid {args.n} x {args.n} = {space.size} designs, {args.warmup} leaps each, "
          f"paper-sim; cpu_count {os.cpu_count()}")
    print(f"{'path':40s} {'designs':>8s} {'wall s':>9s} {'designs/s':>10s}")
    for name, n, t, rate in rows:
        print(f"{name:40s} {n:8d} {t:9.2f} {rate:10.2f}")
    print(f"distributed overhead over the local pool: {t_dist / t_pool - 1:+.1%}")
    print(f"parallel speed-up of the pool over serial: {t_serial * space.size / t_pool:.2f}x")
    print(f"distributed results equal the pool's bit for bit: {same}")
    print(f"stable designs: {summary.stable}, failed: {summary.failed}, gaits: {summary.gaits}")


if __name__ == "__main__":
    main()
