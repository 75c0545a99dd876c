"""The course suite: how each controller climbs the seeded courses, kind by kind and tier by tier.

For every kind (taper, steps, pegs, tilt, mixed) and tier (easy, moderate, hard) it draws the
courses ``course(kind, tier, seed)`` for seeds 0 .. ``--per`` - 1 (``--length`` m of
features above y = 0.05 m) and climbs each with every controller named, one leap per
decision (:class:`dynaclimb.simulation.compiled.stepper.LeapStepper`):

* ``open``: the paper's drive at every landing (open loop);
* ``lqr``: :class:`dynaclimb.control.returnmap.ReturnMapController`, linearised on the
  parallel channel's gait.

A course is climbed when the CoM passes its top (0.05 m + length) within ``--leaps`` leaps;
it fails when a leap does not land (a fall, a jam, leaving the channel) or the budget runs
out.  Per controller, kind and tier the table gives the share of courses climbed, the mean
climb rate of the climbed ones (m/s, height gained over time), their drive energy per metre
(J/m, the drive's positive work over the height gained), and the leaps per second of the
whole row (CPU, summed over the worker processes).

Usage::

    .venv/bin/python benchmarks/bench_courses.py [--per 100] [--controllers open,lqr]
        [--kinds taper,steps,pegs,tilt,mixed] [--tiers easy,moderate,hard] [--length 1.0]
        [--leaps 400] [--workers 2]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

CONTROLLERS = ("open", "lqr")


def _climb(job: tuple) -> tuple:
    """(controller, kind, tier, climbed, climb rate m/s, energy J/m, leaps, cpu s, error) of one
    course; a climb that raises is recorded as not climbed, with its one-line error."""
    try:
        return _climb_one(job) + ("",)
    except Exception as exc:  # a failed climb is a row of the table, never the end of the suite
        name, kind, tier = job[:3]
        return name, kind, tier, False, math.nan, math.nan, 0, 0.0, f"{type(exc).__name__}: {exc}"


def _climb_one(job: tuple) -> tuple:
    from dynaclimb.control.returnmap import ReturnMapController
    from dynaclimb.environment.courses import FLAT_BELOW, course
    from dynaclimb.params import preset
    from dynaclimb.simulation.compiled.stepper import LeapStepper

    name, kind, tier, seed, length, budget = job
    c0 = time.process_time()
    base = preset("paper-sim")
    p = dataclasses.replace(base, environment=course(kind, tier, seed, length))
    top = FLAT_BELOW + length
    ctrl = _CACHE.setdefault("lqr", ReturnMapController(base)) if name == "lqr" else None
    s = LeapStepper(p)
    leap = s.reset()
    y0, t0, work, climbed, n = leap.y_com, leap.t, 0.0, False, 0
    while leap.status == "completed" and n < budget:
        u = (base.drive.A, base.drive.omega, 0.0) if ctrl is None else ctrl.action(leap, s.segment)
        leap = s.step(*u)
        n += 1
        if math.isfinite(leap.motor_work):
            work += max(leap.motor_work, 0.0)
        if leap.status == "completed" and leap.y_com >= top:
            climbed = True
            break
    rise = leap.y_com - y0 if math.isfinite(leap.y_com) else math.nan
    rate = rise / (leap.t - t0) if climbed else math.nan
    energy = work / rise if climbed else math.nan
    return name, kind, tier, climbed, rate, energy, n, time.process_time() - c0


_CACHE: dict = {}


def main(argv: list[str] | None = None) -> None:
    from dynaclimb.environment.courses import KINDS, TIERS

    ap = argparse.ArgumentParser(description="the course suite: success, climb rate, energy per controller")
    ap.add_argument("--per", type=int, default=100, help="courses per kind and tier")
    ap.add_argument("--controllers", default="open,lqr")
    ap.add_argument("--kinds", default=",".join(KINDS))
    ap.add_argument("--tiers", default=",".join(TIERS))
    ap.add_argument("--length", type=float, default=1.0, help="course length (m)")
    ap.add_argument("--leaps", type=int, default=400, help="leap budget per course")
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args(argv)
    names, kinds, tiers = a.controllers.split(","), a.kinds.split(","), a.tiers.split(",")
    for label, given, allowed in (("--controllers", names, CONTROLLERS), ("--kinds", kinds, KINDS),
                                  ("--tiers", tiers, TIERS)):
        bad = [g for g in given if g not in allowed]
        if bad:
            ap.error(f"{label} {','.join(bad)}: allowed {', '.join(allowed)}")
    if a.per < 1 or a.leaps < 1 or a.workers < 1 or not 0.05 <= a.length <= 10.0:
        ap.error("--per, --leaps, --workers: allowed whole numbers >= 1; --length: allowed 0.05-10 m")
    jobs = [(n, k, t, seed, a.length, a.leaps) for n in names for k in kinds for t in tiers
            for seed in range(a.per)]
    wall = time.perf_counter()
    with ProcessPoolExecutor(max_workers=a.workers) as pool:
        results = list(pool.map(_climb, jobs, chunksize=4))
    wall = time.perf_counter() - wall
    print(f"course suite: {a.per} courses per kind and tier, {a.length:g} m, budget {a.leaps} leaps; "
          f"{len(jobs)} climbs in {wall:.0f} s on {a.workers} workers; {time.strftime('%Y-%m-%d')}")
    print(f"{'controller':10s} {'kind':7s} {'tier':9s} {'climbed':>8s} {'rate m/s':>9s} {'J/m':>8s} "
          f"{'leaps/s':>8s}")
    for n in names:
        for k in kinds:
            for t in tiers:
                rows = [r for r in results if r[:3] == (n, k, t)]
                ok = [r for r in rows if r[3]]
                rate = np.mean([r[4] for r in ok]) if ok else math.nan
                energy = np.mean([r[5] for r in ok]) if ok else math.nan
                speed = sum(r[6] for r in rows) / max(sum(r[7] for r in rows), 1e-12)
                print(f"{n:10s} {k:7s} {t:9s} {len(ok):4d}/{len(rows):<3d} {rate:9.4f} {energy:8.1f} "
                      f"{speed:8.0f}")
    errors = [r for r in results if r[8]]
    for r in errors[:10]:
        print(f"error: {r[0]} {r[1]}-{r[2]}: {r[8]}")
    if len(errors) > 10:
        print(f"... and {len(errors) - 10} more errors")


if __name__ == "__main__":
    main()
