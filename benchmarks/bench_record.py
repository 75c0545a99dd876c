"""What recording dense samples costs the compiled engine, and where that cost goes.

For each preset, in one process after a warm-up call (best of ``--rounds``, ``--leaps`` leaps
per run, single thread):

- ``unrecorded``: the engine's loop without samples (``compiled.loop.run``, want_samples off);
- ``recorded loop``: the same loop writing a sample every ``tolerances.sample_dt`` and at every
  event (a full state evaluation of the mode's chart, its forces and energies);
- ``column copies``: turning the loop's row-per-sample buffer into the Trajectory's columns;
- ``recorded, all``: ``compiled.simulate(record=True)``, the two above and the event log.

It prints microseconds per leap, the ratio to the unrecorded run, and the samples per leap.

Usage:  .venv/bin/python benchmarks/bench_record.py [--leaps 2000] [--rounds 3]
        [--presets paper-sim,paper-experiment]
"""

from __future__ import annotations

import argparse
import sys
import time

from dynaclimb import params
from dynaclimb.simulation import compiled
from dynaclimb.simulation.compiled import api, loop
from dynaclimb.simulation.compiled.layout import pack


def _columns(SM, n):
    S = SM[:n]
    return ([S[:, 0].copy(), S[:, 1:5].copy(), S[:, 5:9].copy(), S[:, 10:18].reshape(-1, 4, 2).copy()]
            + [S[:, k].copy() for k in range(18, 24)])


def measure(name: str, leaps: int, rounds: int) -> list[str]:
    p = params.preset(name)
    P, start, t_end = pack(p), api.start_vector(p), api.default_t_end(p, leaps)

    def run(record: bool):
        return loop.run(P, start, leaps, t_end, True, record, 0, 1e12, False)

    run(False), run(True), compiled.simulate(p, leaps=20, record=True)  # compiled code loaded
    best = {"unrecorded": 1e99, "recorded loop": 1e99, "column copies": 1e99, "recorded, all": 1e99}
    samples = 0
    for _ in range(rounds):
        t0 = time.perf_counter()
        run(False)
        t1 = time.perf_counter()
        out = run(True)
        t2 = time.perf_counter()
        _columns(out[11], out[12])
        t3 = time.perf_counter()
        traj = compiled.simulate(p, leaps=leaps, record=True)
        t4 = time.perf_counter()
        for key, dt in (("unrecorded", t1 - t0), ("recorded loop", t2 - t1), ("column copies", t3 - t2),
                        ("recorded, all", t4 - t3)):
            best[key] = min(best[key], dt)
        samples = len(traj.t)
    base = best["unrecorded"]
    return [f"{name:<18}{key:<16}{1e6 * dt / leaps:>11.1f}{dt / base:>14.2f}{samples / leaps:>16.0f}"
            for key, dt in best.items()]


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--leaps", type=int, default=2000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--presets", default="paper-sim,paper-experiment")
    args = ap.parse_args(argv)
    names = [n.strip() for n in args.presets.split(",") if n.strip()]
    bad = [n for n in names if n not in params.PRESETS]
    if args.leaps < 1 or args.rounds < 1 or bad or not names:
        print(f"bench_record: --leaps and --rounds must be >= 1 and --presets among "
              f"{', '.join(params.PRESETS)} (got {args.leaps}, {args.rounds}, {args.presets!r})",
              file=sys.stderr)
        return 2
    print(f"recording cost, {args.leaps} leaps per run, best of {args.rounds}, single thread")
    print(f"{'preset':<18}{'what':<16}{'us / leap':>11}{'x unrecorded':>14}{'samples / leap':>16}")
    for name in names:
        for row in measure(name, args.leaps, args.rounds):
            print(row)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
