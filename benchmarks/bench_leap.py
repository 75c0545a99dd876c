"""Benchmark (not a test): simulation cost per leap, with and without dense recording.

For each preset, runs ``simulate(p, leaps=N)`` ``--repeat`` times with ``record=True`` and
with ``record=False``, keeps the best wall time of each, and prints a table:

    preset, record, leaps simulated, status, wall seconds (best), seconds per leap,
    integrator function evaluations per leap (traj.stats["nfev"]), samples,
    and the ratio of the best record=True time to the best record=False time.

Usage:  .venv/bin/python benchmarks/bench_leap.py [--leaps 40] [--repeat 3] [--plain]
"""

from __future__ import annotations

import argparse
import time

from dynaclimb.simulation import simulate
from dynaclimb.params import preset

PRESETS = ("paper-sim", "paper-experiment")


def bench(name: str, leaps: int, repeat: int, record: bool) -> dict:
    params = preset(name)
    best = float("inf")
    traj = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        traj = simulate(params, leaps=leaps, record=record)
        best = min(best, time.perf_counter() - t0)
    n = int(traj.stats.get("leaps", 0))
    nfev = int(traj.stats["nfev"])
    return dict(preset=name, record=record, leaps=n, status=traj.status.value, wall=best,
                per_leap=best / n if n else float("nan"),
                nfev_per_leap=nfev / n if n else float("nan"), samples=len(traj.t))


def rows(leaps: int, repeat: int) -> list[list[str]]:
    out = []
    for name in PRESETS:
        rec = bench(name, leaps, repeat, record=True)
        bare = bench(name, leaps, repeat, record=False)
        ratio = rec["wall"] / bare["wall"]
        for r in (rec, bare):
            out.append([r["preset"], "yes" if r["record"] else "no", str(r["leaps"]), r["status"],
                        f"{r['wall']:.3f}", f"{r['per_leap'] * 1e3:.2f}",
                        f"{r['nfev_per_leap']:.0f}", str(r["samples"]),
                        f"{ratio:.2f}" if r["record"] else ""])
    return out


_TEXT_COLUMNS = (0, 1, 3)  # preset, record, status; the rest are numbers

HEADER = ["preset", "record", "leaps", "status", "wall s (best)", "ms / leap", "nfev / leap",
          "samples", "record / no-record"]


def print_plain(table: list[list[str]], title: str) -> None:
    widths = [max(len(h), *(len(r[i]) for r in table)) for i, h in enumerate(HEADER)]
    print(title)
    print("  ".join(h.ljust(w) for h, w in zip(HEADER, widths)))
    print("  ".join("-" * w for w in widths))
    for r in table:
        print("  ".join(c.ljust(w) if i in _TEXT_COLUMNS else c.rjust(w)
                        for i, (c, w) in enumerate(zip(r, widths))))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--leaps", type=int, default=40, help="leaps per run (default 40)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per case; the best counts (default 3)")
    ap.add_argument("--plain", action="store_true", help="plain-text table instead of rich")
    args = ap.parse_args(argv)
    if args.leaps < 1 or args.repeat < 1:
        ap.error("--leaps and --repeat must be >= 1")
    simulate(preset("paper-sim"), leaps=1, record=False)  # warm-up: imports, first calls
    table = rows(args.leaps, args.repeat)
    title = f"simulate(p, leaps={args.leaps}), best of {args.repeat}"
    if not args.plain:
        try:
            from rich.console import Console
            from rich.table import Table
        except ImportError:
            args.plain = True
    if args.plain:
        print_plain(table, title)
        return
    t = Table(title=title)
    for i, h in enumerate(HEADER):
        t.add_column(h, justify="left" if i in _TEXT_COLUMNS else "right")
    for r in table:
        t.add_row(*r)
    Console(width=140).print(t)


if __name__ == "__main__":
    main()
