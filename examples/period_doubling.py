"""Period doubling of the climbing gait as the pendulum length l_p varies.

Reproduces docs/period-doubling.md: the symmetric period-1 gait of the paper-sim robot
(bottom-corner landings, l_p >= 0.085 m) is followed by continuation through its period
doubling to period 2 and the period-2 orbit's doubling to period 4, with the Floquet
multipliers at every step; a brute-force sweep (simulation from rest, the last 16
landings after 60 leaps) is drawn under it.  Writes docs/img/bifurcation-<param>.png
and prints the located bifurcations.

    python examples/period_doubling.py                      # paper-sim, l_p (~3 min, 2 cores)
    python examples/period_doubling.py --preset paper-experiment --start 0.09 --stop 0.21 \\
        --brute 0.06 0.21 --out docs/img/bifurcation-l_p-paper-experiment.png

The continuation runs in one worker process while the brute-force values are shared out
among the others (``--processes``, default 2).
"""

from __future__ import annotations

import argparse
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from dynaclimb.analysis import bifurcation as bf
from dynaclimb.model import kinematics as model
from dynaclimb import params as P
from dynaclimb.plot.bifurcation import plot_bifurcation
from dynaclimb.plot.style import save_figure

ROOT = Path(__file__).resolve().parents[1]


def run_continuation(preset: str, name: str, values: np.ndarray, max_period: int):
    lines: list[str] = []
    t0 = time.perf_counter()

    def log(msg: str) -> None:
        lines.append(f"[{time.perf_counter() - t0:6.1f} s] {msg}")

    result = bf.continue_period1(P.preset(preset), name, values, max_period=max_period, log=log)
    return result, lines, time.perf_counter() - t0


def run_brute(preset: str, name: str, values: np.ndarray):
    return bf.brute_force(P.preset(preset), name, values, processes=1)


def merge(parts: list[bf.BruteForceResult]) -> bf.BruteForceResult:
    first = parts[0]
    cat = {f: np.concatenate([getattr(r, f) for r in parts])
           for f in ("values", "theta", "z", "corner", "dy", "leap_time", "period", "dy_leap",
                     "gait", "status", "message", "ok")}
    return bf.BruteForceResult(name=first.name, unit=first.unit, start=first.start,
                               engine=first.engine, **cat)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--preset", default="paper-sim")
    ap.add_argument("--param", default="l_p", help="flat parameter name (default l_p)")
    ap.add_argument("--start", type=float, default=0.085, help="continuation start value")
    ap.add_argument("--stop", type=float, default=0.135, help="continuation end value")
    ap.add_argument("--step", type=float, default=0.0025, help="continuation step")
    ap.add_argument("--brute", type=float, nargs=2, default=(0.05, 0.14),
                    metavar=("LO", "HI"), help="brute-force range")
    ap.add_argument("--brute-n", type=int, default=121, help="brute-force values")
    ap.add_argument("--max-period", type=int, default=8)
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--out", type=Path, default=None,
                    help="figure path (default docs/img/bifurcation-<param>.png)")
    args = ap.parse_args()

    t_start = time.perf_counter()
    sign = 1.0 if args.stop >= args.start else -1.0
    values = np.arange(args.start, args.stop + sign * 0.5 * abs(args.step), sign * abs(args.step))
    brute_values = np.linspace(args.brute[0], args.brute[1], args.brute_n)
    workers = max(1, args.processes)
    chunks = np.array_split(brute_values, max(1, 4 * workers))
    with ProcessPoolExecutor(max_workers=workers) as pool:
        cont = pool.submit(run_continuation, args.preset, args.param, values, args.max_period)
        parts = [pool.submit(run_brute, args.preset, args.param, c) for c in chunks if len(c)]
        result, lines, t_cont = cont.result()
        brute = merge([f.result() for f in parts])
    wall = time.perf_counter() - t_start

    unit = bf.parameter_unit(args.param)
    print(f"{args.preset}: {args.param} continued over {values[0]:g} .. {values[-1]:g} {unit} "
          f"in steps of {abs(args.step):g}; brute force over {brute_values[0]:g} .. "
          f"{brute_values[-1]:g} ({len(brute_values)} values)")
    print("\n".join(lines))
    print("\nbranches:")
    for k, br in enumerate(result.branches):
        if not len(br):
            print(f"  #{k} period-{br.period}: no point ({br.end})")
            continue
        stable = br.stable
        ended = f"; ended: {br.end}" if br.end else ""
        print(f"  #{k} period-{br.period}: {br.values[0]:.6g} .. {br.values[-1]:.6g} {unit}, "
              f"stable at {stable.sum()}/{len(br)} points{ended}")
        for i in sorted({0, len(br) // 2, len(br) - 1}):
            corners = ", ".join(model.CORNERS[c] for c in br.corners[i])
            print(f"      {args.param} = {br.values[i]:.6g}: landing theta "
                  f"{np.round(br.theta[i], 4).tolist()} rad on [{corners}], dy/leap "
                  f"{br.dy_leap[i] * 1e3:.3f} mm, multipliers "
                  f"[{', '.join(bf._fmt_complex(m) for m in br.multipliers[i])}]")
            for j, leap in enumerate(br.sequence[i]):
                print(f"          leap {j + 1}: {leap}")
    print("\nbifurcations:")
    for b in result.bifurcations:
        print("  " + b.describe())
        if b.sequence_before != b.sequence_after and b.sequence_after:
            print(f"      contact sequence before: {' | '.join(b.sequence_before)}")
            print(f"      contact sequence after:  {' | '.join(b.sequence_after)}")
    chain = result.cascade()
    print("\nperiod-doubling cascade: " + (" -> ".join(
        f"{b.period}->{2 * b.period} at {b.value:.7g}{'' if b.smooth else ' (border collision)'}"
        for b in chain) or "none found"))
    ratios = result.feigenbaum()
    if ratios.size:
        print("Feigenbaum ratios: " + ", ".join(f"{r:.3f}" for r in ratios)
              + " (4.669 asymptotically)")
    else:
        print(f"Feigenbaum ratio: needs three doublings, {len(chain)} found")
    gaits: dict[str, list[float]] = {}
    for v, g in zip(brute.values, brute.gait):
        gaits.setdefault(str(g), []).append(float(v))
    print("\nbrute force (from rest): " + "; ".join(
        f"{g}: {len(vs)} values in {min(vs):.4g}..{max(vs):.4g}" for g, vs in gaits.items()))

    out = args.out or ROOT / "docs" / "img" / f"bifurcation-{args.param}.png"
    fig = plot_bifurcation(result, brute, title=(
        f"{args.preset}: gait against {args.param} (continuation with multipliers, "
        "and simulation from rest)"))
    save_figure(fig, out, dpi=150)
    print(f"\nwrote {out}")
    print(f"continuation {t_cont:.0f} s; total wall time {wall:.0f} s on {workers} processes")


if __name__ == "__main__":
    main()
