"""Two versions of dynaclimb side by side: the compiled engine's leaps/s and the stability map.

For this checkout's ``src`` and another one (``--other DIR``, e.g. an older checkout's
``src``), each measurement runs in a fresh process with ``PYTHONPATH`` set to that
``src`` (numba caches each version beside its own sources), alternating between the two
versions ``--rounds`` times so that the shared machine's load falls on both alike:

- ``stream``: ``dynaclimb.simulation.compiled.stream(params, --leaps)`` on each case (after
  one warm-up call), best of 5 in the process; microseconds per leap and the RHS
  evaluations of a 40-leap ``compiled.simulate`` (``stats["nfev"]``);
- ``map`` (with ``--map N``): ``dynaclimb stability-map`` of paper-sim over A 0.3-0.7 rad,
  omega 50-90 rad/s, N x N, wall time of the command; then the two maps compared design by
  design (gait labels, largest |difference| of dy_leap and of the largest multiplier).

Both versions must provide ``compiled.stream`` and ``compiled.simulate``.  Prints one table.

Usage:  .venv/bin/python benchmarks/bench_versions.py --other DIR [--rounds 3]
        [--leaps 2000] [--map 0]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CASES = {"paper-sim": ("paper-sim", []),
         "paper-two-point": ("paper-two-point", []),
         "paper-sim, A=0.68, omega=62.6": ("paper-sim", ["A=0.68", "omega=62.6"])}

_CHILD = r"""
import json, sys, time
from dynaclimb import params
from dynaclimb.simulation import compiled
preset, items, n = sys.argv[1], json.loads(sys.argv[2]), int(sys.argv[3])
p = params.with_overrides(params.preset(preset), items)
compiled.stream(p, 40)
best = float("inf")
for _ in range(5):
    t0 = time.perf_counter()
    compiled.stream(p, n)
    best = min(best, time.perf_counter() - t0)
nfev = compiled.simulate(p, leaps=40, record=False).stats["nfev"]
print(json.dumps({"us_per_leap": best / n * 1e6, "nfev": nfev}))
"""


def child(src: str, args: list[str]) -> dict:
    env = {**os.environ, "PYTHONPATH": src}
    out = subprocess.run([sys.executable, "-c", _CHILD, *args], capture_output=True, text=True,
                         env=env, check=True)
    return json.loads(out.stdout)


def map_run(src: str, n: int, out: Path) -> float:
    env = {**os.environ, "PYTHONPATH": src}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "dynaclimb.cli", "stability-map", "--x", f"A=0.3:0.7:{n}",
                    "--y", f"omega=50:90:{n}", "--out", str(out)], capture_output=True, text=True,
                   env=env, check=True)
    return time.perf_counter() - t0


def compare_maps(a: Path, b: Path) -> str:
    import numpy as np
    import xarray as xr

    with xr.open_dataset(a, engine="scipy") as x, xr.open_dataset(b, engine="scipy") as y:
        same = int((x.gait.values == y.gait.values).sum())
        ddy = float(np.nanmax(np.abs(x.dy_leap.values - y.dy_leap.values)))
        dm = float(np.nanmax(np.abs(x.max_abs_multiplier.values - y.max_abs_multiplier.values)))
        return (f"{same} of {x.gait.size} gait labels equal; max |d dy_leap| {ddy:.2g} m; "
                f"max |d multiplier| {dm:.2g}")


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, not usage + message
        sys.exit(f"bench_versions: {message}; see --help")


def main() -> None:
    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--other", required=True, help="the other version's src directory")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--leaps", type=int, default=2000)
    ap.add_argument("--map", type=int, default=0, help="also time an N x N stability map")
    a = ap.parse_args()
    this = str(Path(__file__).resolve().parents[1] / "src")
    other = str(Path(a.other).resolve())
    if not (Path(other) / "dynaclimb").is_dir():
        sys.exit(f"bench_versions: --other {a.other} has no dynaclimb package; give a checkout's src")
    if a.rounds < 1 or a.leaps < 1 or a.map < 0:
        sys.exit("bench_versions: --rounds and --leaps must be >= 1 and --map >= 0")
    versions = {"this": this, "other": other}
    rows = []
    for name, (preset, items) in CASES.items():
        best = {v: float("inf") for v in versions}
        nfev = {}
        for _ in range(a.rounds):
            for v, src in versions.items():
                r = child(src, [preset, json.dumps(items), str(a.leaps)])
                best[v] = min(best[v], r["us_per_leap"])
                nfev[v] = r["nfev"]
        rows.append([name, f"{best['this']:.1f}", f"{best['other']:.1f}",
                     f"{best['this'] / best['other']:.2f}", f"{nfev['this']} / {nfev['other']}"])
    print(f"bench_versions: this = {this}, other = {other}; best of {a.rounds} rounds, "
          f"{a.leaps} leaps per stream")
    header = ["case", "this us / leap", "other us / leap", "this / other", "nfev (40 leaps) this / other"]
    widths = [max(len(str(r[k])) for r in rows + [header]) for k in range(len(header))]
    for r in [header] + rows:
        print("  ".join(str(c).ljust(w) for c, w in zip(r, widths)))
    if a.map:
        with tempfile.TemporaryDirectory() as tmp:
            paths = {v: Path(tmp) / f"{v}.nc" for v in versions}
            times = {v: float("inf") for v in versions}
            for _ in range(a.rounds):
                for v, src in versions.items():
                    times[v] = min(times[v], map_run(src, a.map, paths[v]))
            print(f"stability map {a.map} x {a.map} (best of {a.rounds}): this {times['this']:.1f} s, "
                  f"other {times['other']:.1f} s; {compare_maps(paths['this'], paths['other'])}")


if __name__ == "__main__":
    main()
