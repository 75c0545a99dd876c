"""Benchmark (not a test): dynaclimb's exact hybrid simulation beside MuJoCo's soft contacts.

In one process and one run it simulates paper-sim (or ``--preset``)

* with dynaclimb: ``dynaclimb.simulate(p, leaps=N, record=False)`` (and, if ``simulate`` has an
  ``engine`` argument, with ``engine="reference"`` and ``engine="auto"``), dy_leap from
  ``metrics.summarize``;
* with MuJoCo: the model of ``dynaclimb.export.mjcf.to_mjcf``, stepped from Python (``mj_step`` in a
  loop, the servo's ctrl = (phi_d(t), phi_dot_d(t)) set before every step).  A leap ends at
  a contact onset on the wall opposite the previous one (contacts read from
  ``data.contact``), as in ``metrics.leap_table``; dy_leap is the robot's CoM height gain
  per leap, impact to impact, averaged over the leaps after a transient (the first half of
  the leaps, at least ``--transient``).

MuJoCo's step starts at ``--dt`` (1e-3 s) and is halved until dy_leap moves less than
``--rel-tol`` (1 %) between two halvings; the time per leap is reported for every step
tried and the converged one is marked.  A table then compares: engine, step / tolerance,
seconds per leap, dy_leap (mm), ratio of seconds per leap to the dynaclimb run.

Usage:  .venv/bin/python benchmarks/bench_mujoco.py [--preset paper-sim] [--leaps 40]
        [--dt 1e-3] [--min-dt 1e-6] [--rel-tol 0.01] [--repeat 1] [--contact-study]
"""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import math
import platform
import sys
import time
from collections.abc import Callable

try:
    import mujoco
except ImportError:  # one line, as promised by benchmarks/README.md
    sys.exit("bench_mujoco: mujoco is not installed; install it with "
             ".venv/bin/pip install -e '.[bench]'")

import numpy as np

from dynaclimb.export import mjcf
from dynaclimb.simulation import simulate
from dynaclimb.analysis.metrics import summarize
from dynaclimb.params import ClimberParams, preset


@dataclasses.dataclass
class MjRun:
    """One MuJoCo run: leap impacts and what they give.

    ``wall`` and ``cpu`` are the stepping loop's wall-clock and process CPU time (s),
    ``impacts`` its leap impacts (t s, wall 0 left / 1 right, CoM height m), ``dys`` the CoM
    height gain (m) of each leap, ``period`` the gait's period in leaps (0: none found)."""

    timestep: float
    wall: float
    steps: int
    leaps: int
    status: str
    dy_leap: float
    dy_bound: float
    leap_time: float
    impacts: list = dataclasses.field(default_factory=list)
    dys: list = dataclasses.field(default_factory=list)
    period: int = 0
    cpu: float = math.nan

    @property
    def per_leap(self) -> float:
        return self.wall / self.leaps if self.leaps else math.nan


SideRule = Callable[[mujoco.MjData], int]
"""Which walls a step's contacts touch, as a bit mask (1: the left wall, 2: the right one),
read from ``data.contact``; called only at a step with contacts."""


def plane_sides(m: mujoco.MjModel) -> SideRule:
    """The contact-side rule of the planes' model: a contact with the geom ``wall_left`` is
    on the left wall, one with ``wall_right`` on the right (the other geom is a corner)."""
    walls = {m.geom("wall_left").id: 0, m.geom("wall_right").id: 1}

    def sides(d: mujoco.MjData) -> int:
        now = 0
        for g in d.contact.geom.ravel():  # (ncon, 2): a wall and a corner, either order
            w = walls.get(int(g))
            if w is not None:
                now |= 1 << w
        return now

    return sides


def plane_channel(params: ClimberParams, z: np.ndarray) -> tuple[float, float]:
    """x (m) of the left and the right wall at the corners' heights ``z`` (m): the planes
    x = -/+ d/2 at every height."""
    half = 0.5 * params.channel.d
    return -half, half


class LeapCounter:
    """A MuJoCo run's leaps, counted at contact onsets: an onset on the wall opposite the
    last impact's is the next leap's impact (its time, wall and CoM height)."""

    def __init__(self, leaps: int) -> None:
        self.leaps = leaps
        self.impacts: list[tuple[float, int, float]] = []  # (t s, wall, CoM y m)
        self.last_wall = -1

    def onset(self, new: int, t: float, com_y: float) -> bool:
        """A step's new contact sides (bit 1 the left wall) at time t (s): True once the
        run has its leaps (leaps + 1 impacts)."""
        wall = 0 if new & 1 else 1
        if wall == self.last_wall:
            return False
        self.impacts.append((t, wall, com_y))
        self.last_wall = wall
        return len(self.impacts) > self.leaps

    def rises(self) -> tuple[list[float], list[float]]:
        """(dy, time) of each leap between consecutive impacts (m, s)."""
        im = self.impacts
        return ([im[k + 1][2] - im[k][2] for k in range(len(im) - 1)],
                [im[k + 1][0] - im[k][0] for k in range(len(im) - 1)])


def run_mujoco(params: ClimberParams, settings: mjcf.MjcfSettings, leaps: int, transient: int,
               max_periods: float | None = None,
               sides: Callable[[mujoco.MjModel], SideRule] = plane_sides,
               channel: Callable[[ClimberParams, np.ndarray], tuple] = plane_channel) -> MjRun:
    """Step the exported model until ``leaps`` leaps (or a fall, a blow-up, the time limit:
    ``max_periods`` forcing periods, default leaps + 20).

    ``sides(model)`` gives the rule that says which walls a step's contacts touch (a leap
    ends at a contact onset on the wall opposite the previous one); ``channel(params, z)``
    the walls' x (m) at the corners' heights z (m): a corner farther than W / 4 beyond its
    wall has left the channel.  The defaults are the planes' model."""
    m = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(params, settings))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("start").id)
    A, omega, phase = params.drive.A, params.drive.omega, params.drive.phase
    Jw2 = mjcf.phi_armature(params, settings) * omega * omega
    dt = m.opt.timestep
    body = m.body("body").id
    contact_sides = sides(m)
    corners = [m.geom(mjcf.corner_geom_name(c)).id for c in mjcf.model.CORNERS]
    slack = 0.25 * params.robot.W
    t_end = d.time + (max_periods or (leaps + 20)) * 2 * math.pi / omega
    mujoco.mj_forward(m, d)
    y_start = float(d.subtree_com[body][2])
    counter = LeapCounter(leaps)
    prev = 0  # bit mask of walls in contact at the previous step
    status = "time limit"
    sin, cos = math.sin, math.cos
    ctrl = d.ctrl
    steps = 0
    t0, c0 = time.perf_counter(), time.process_time()
    while d.time < t_end:
        arg = omega * d.time + phase
        s = A * sin(arg)
        ctrl[0] = s
        ctrl[1] = A * omega * cos(arg)
        ctrl[2] = -Jw2 * s
        mujoco.mj_step(m, d)
        steps += 1
        now = contact_sides(d) if d.ncon else 0
        new = now & ~prev
        prev = now
        # contacts and subtree_com of this step belong to the pre-step state
        if new and counter.onset(new, d.time - dt, float(d.subtree_com[body][2])):
            status = "completed"
            break
        if steps % 256 == 0:
            if not np.all(np.isfinite(d.qpos)) or d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number:
                status = "unstable"
                break
            if d.subtree_com[body][2] < y_start - params.tolerances.fall_distance:
                status = "fell"
                break
            xs, zs = d.geom_xpos[corners, 0], d.geom_xpos[corners, 2]
            lo, hi = channel(params, zs)
            if np.any(xs < lo - slack) or np.any(xs > hi + slack):
                status = "left channel"
                break
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    dys, times = counter.rises()
    period, dy, bound, leap_time = steady_mean(dys, times, transient, dt)
    return MjRun(timestep=dt, wall=wall, steps=steps, leaps=len(dys), status=status, dy_leap=dy,
                 dy_bound=bound, leap_time=leap_time, period=period, impacts=counter.impacts, dys=dys,
                 cpu=cpu)


def steady_mean(dys: list[float], times: list[float], transient: int, dt: float
                ) -> tuple[int, float, float, float]:
    """(period, dy_leap, bound, leap time) over the steady leaps (after the transient).

    The steady leaps are those after ``max(transient, half the leaps)``.  dy_leap is their
    mean: the CoM height gained from the first steady impact to the last, divided by the
    leaps (the sum telescopes), so ``bound`` = the peak-to-peak scatter of the impact
    heights about that straight climb, divided by the leaps, bounds its error for any gait.
    The period n (1..8 leaps, 0: none found) is the smallest for which dy and the leap
    time repeat to 2 % of dy_leap + 2 steps and 0.2 % of the leap time; MuJoCo sees an
    impact only to within a step, and a soft impact's first touch jitters by a few.
    """
    first = max(transient, len(dys) // 2)
    dy_s, t_s = np.array(dys[first:]), np.array(times[first:])
    if len(dy_s) == 0:
        return 0, math.nan, math.nan, math.nan
    n_leaps = len(dy_s)
    y = np.concatenate([[0.0], np.cumsum(dy_s)])
    dy = float(y[-1] / n_leaps)
    bound = float(np.ptp(y - dy * np.arange(n_leaps + 1)) / n_leaps)
    tol_dy = 0.02 * abs(dy) + 2.0 * dt * 1.0  # 1 m/s: the CoM's speed scale at impact
    tol_t = 2e-3 * float(np.mean(t_s))
    period = 0
    for n in range(1, 9):
        if n_leaps < 2 * n + 1:
            break
        if (np.max(np.abs(dy_s[n:] - dy_s[:-n])) < tol_dy
                and np.max(np.abs(t_s[n:] - t_s[:-n])) < tol_t):
            period = n
            break
    return period, dy, bound, float(np.mean(t_s))


def converge(params: ClimberParams, settings: mjcf.MjcfSettings, leaps: int, transient: int,
             dt0: float, min_dt: float, rel_tol: float, log=print) -> tuple[list[MjRun], MjRun | None]:
    """Halve the step from dt0 until dy_leap moves less than rel_tol; (runs, converged run)."""
    runs: list[MjRun] = []
    dt = dt0
    while dt >= min_dt * (1 - 1e-9):
        s = dataclasses.replace(settings, timestep=dt)
        run = run_mujoco(params, s, leaps, transient)
        runs.append(run)
        log(f"  mujoco dt = {dt:.3g} s: {run.status}, {run.leaps} leaps, dy_leap = "
            f"{run.dy_leap * 1e3:.4f} mm +- {run.dy_bound * 1e3:.3f} mm, {gait(run)}, "
            f"{run.per_leap * 1e3:.2f} ms / leap, {run.steps} steps")
        if len(runs) >= 2:
            a, b = runs[-2], runs[-1]
            if (a.status == b.status == "completed" and math.isfinite(a.dy_leap)
                    and abs(b.dy_leap - a.dy_leap) < rel_tol * abs(b.dy_leap)):
                return runs, b
        dt /= 2
    return runs, None


def gait(run: MjRun) -> str:
    """A label like metrics' gait: period-n climbing, irregular, or the status."""
    if run.status != "completed":
        return run.status
    kind = f"period-{run.period}" if run.period else "irregular"
    return f"{kind} {'climbing' if run.dy_leap > 0 else 'not climbing'}"


def run_dynaclimb(params: ClimberParams, leaps: int, engine: str | None, repeat: int,
                  label: str = "") -> dict:
    """Best-of-``repeat`` ``simulate(record=False)`` and its summary."""
    kwargs = {} if engine is None else {"engine": engine}
    best = math.inf
    traj = None
    for _ in range(repeat):
        t0 = time.perf_counter()
        traj = simulate(params, leaps=leaps, record=False, **kwargs)
        best = min(best, time.perf_counter() - t0)
    s = summarize(traj)
    n = int(traj.stats.get("leaps", s.leaps))
    tol = params.tolerances
    name = f"dynaclimb {engine}" if engine else "dynaclimb"
    return dict(engine=name + label, step=f"rtol {tol.rtol:g}, atol {tol.atol:g}",
                per_leap=best / n if n else math.nan, dy_leap=s.dy_leap, leaps=n,
                status=traj.status.value, gait=s.gait, leap_time=s.leap_time)


def print_table(header: list[str], table: list[list[str]], text_columns: int = 2,
                trailing_text: int = 0) -> None:
    """Columns padded to width: the first ``text_columns`` and the last ``trailing_text``
    left-aligned (text), the others right-aligned (numbers)."""
    widths = [max(len(h), *(len(r[i]) for r in table)) for i, h in enumerate(header)]
    left = set(range(text_columns)) | set(range(len(header) - trailing_text, len(header)))
    print("  ".join(h.ljust(w) if i in left else h.rjust(w)
                    for i, (h, w) in enumerate(zip(header, widths))).rstrip())
    print("  ".join("-" * w for w in widths))
    for r in table:
        print("  ".join(c.ljust(w) if i in left else c.rjust(w)
                        for i, (c, w) in enumerate(zip(r, widths))).rstrip())
    print()


CONTACT_STUDY = [
    ("solref (1e-3, 1), dt 2.5e-4", dict(solref=(1e-3, 1.0), timestep=2.5e-4)),
    ("solref (2e-4, 1), dt 5e-5", dict(solref=(2e-4, 1.0), timestep=5e-5)),
    ("solref (2e-4, 2), dt 5e-5", dict(solref=(2e-4, 2.0), timestep=5e-5)),
    ("solref (1e-4, 2), dt 2.5e-5", dict(solref=(1e-4, 2.0), timestep=2.5e-5)),
    ("solref (5e-5, 2), dt 1.25e-5", dict(solref=(5e-5, 2.0), timestep=1.25e-5)),
    ("solref (5e-5, 2), dt 1.25e-5, noslip 20",
     dict(solref=(5e-5, 2.0), timestep=1.25e-5, noslip_iterations=20)),
    ("solref (5e-5, 2), dt 1.25e-5, impratio 100",
     dict(solref=(5e-5, 2.0), timestep=1.25e-5, impratio=100.0)),
    ("solref (2.5e-5, 2), dt 6.25e-6", dict(solref=(2.5e-5, 2.0), timestep=6.25e-6)),
]
"""MuJoCo contact settings tried by --contact-study (each at about a quarter of its timeconst)."""


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="paper-sim")
    ap.add_argument("--leaps", type=int, default=60, help="leaps per run (default 60)")
    ap.add_argument("--transient", type=int, default=20, help="leaps dropped before averaging "
                    "(at least half the leaps are dropped; default 20)")
    ap.add_argument("--dt", type=float, default=1e-3, help="first MuJoCo step (s, default 1e-3)")
    ap.add_argument("--min-dt", type=float, default=2e-6, help="smallest MuJoCo step tried (s)")
    ap.add_argument("--rel-tol", type=float, default=0.01, help="dy_leap convergence (relative)")
    ap.add_argument("--repeat", type=int, default=1, help="dynaclimb runs per engine (best counts)")
    ap.add_argument("--contact-study", action="store_true",
                    help="also: MuJoCo under other contact settings, dynaclimb with finite mu")
    args = ap.parse_args(argv)
    if args.leaps < 4 or args.repeat < 1 or not 0 < args.min_dt <= args.dt:
        ap.error("need --leaps >= 4, --repeat >= 1 and 0 < --min-dt <= --dt")
    params = preset(args.preset)
    settings = mjcf.MjcfSettings()
    print(f"{args.preset}: dynaclimb vs MuJoCo {mujoco.__version__}; python "
          f"{platform.python_version()}, numpy {np.__version__}; {args.leaps} leaps per run")
    print(f"MJCF settings: {settings.integrator}, solref {settings.solref}, solimp {settings.solimp}, "
          f"condim {settings.condim}, friction {settings.friction_unbounded:g} (mu = inf), "
          f"cone {settings.cone}, impratio {settings.impratio:g}, noslip {settings.noslip_iterations}")

    simulate(params, leaps=1, record=False)  # warm-up: imports, first calls
    engines: list[str | None] = [None]
    if "engine" in inspect.signature(simulate).parameters:
        engines = ["reference", "auto"]
    rows = [run_dynaclimb(params, args.leaps, e, args.repeat) for e in engines]
    ref = rows[0]
    for r in rows:
        print(f"  {r['engine']}: {r['status']}, {r['leaps']} leaps, {r['gait']}, dy_leap = "
              f"{r['dy_leap'] * 1e3:.4f} mm, {r['per_leap'] * 1e3:.2f} ms / leap")

    runs, conv = converge(params, settings, args.leaps, args.transient, args.dt, args.min_dt,
                          args.rel_tol)
    print()
    fastest = min(rows, key=lambda r: r["per_leap"])

    def off(dy):  # relative distance from the exact model's dy_leap
        return f"{abs(dy - ref['dy_leap']) / abs(ref['dy_leap']):.1%}" if math.isfinite(dy) else "-"

    table = [[r["engine"], r["step"], f"{r['per_leap']:.4g}", f"{r['dy_leap'] * 1e3:.4f}", r["gait"],
              off(r["dy_leap"]), f"{r['per_leap'] / ref['per_leap']:.3g}",
              f"{r['per_leap'] / fastest['per_leap']:.3g}"] for r in rows]
    for run in runs:
        mark = " (converged)" if run is conv else ""
        done = run.status == "completed"
        dy = f"{run.dy_leap * 1e3:.4f} +- {run.dy_bound * 1e3:.3f}" if done else "-"
        table.append([f"mujoco {settings.integrator}{mark}", f"dt {run.timestep:.4g} s",
                      f"{run.per_leap:.4g}", dy, gait(run), off(run.dy_leap) if done else "-",
                      f"{run.per_leap / ref['per_leap']:.3g}",
                      f"{run.per_leap / fastest['per_leap']:.3g}"])
    print_table(["engine", "step / tolerance", "s / leap", "dy_leap (mm)", "gait",
                 "dy off exact", f"x {ref['engine']}", f"x {fastest['engine']}"], table)
    done = [r for r in runs if r.status == "completed"]
    if done:
        # MuJoCo's cost at a 2e-5 s step, the usual comparison, interpolated in log-log
        steps = np.log([r.timestep for r in done])
        cost = np.log([r.per_leap for r in done])
        order = np.argsort(steps)
        at = float(np.exp(np.interp(np.log(2e-5), steps[order], cost[order])))
        finest = min(done, key=lambda r: r.timestep)
        print(f"MuJoCo at dt = 2e-5 s (interpolated): {at * 1e3:.2f} ms / leap = "
              f"{at / fastest['per_leap']:.0f} x {fastest['engine']}; at its finest step "
              f"{finest.timestep:.3g} s: {finest.per_leap * 1e3:.2f} ms / leap = "
              f"{finest.per_leap / fastest['per_leap']:.0f} x, dy_leap still {off(finest.dy_leap)} "
              f"off the exact model")
    if conv is not None:
        print(f"MuJoCo's converged dy_leap = {conv.dy_leap * 1e3:.4f} mm at dt = {conv.timestep:.4g} s "
              f"({conv.per_leap * 1e3:.2f} ms / leap) vs dynaclimb's {ref['dy_leap'] * 1e3:.4f} mm: "
              f"ratio {conv.dy_leap / ref['dy_leap']:.3f}; leap time {conv.leap_time * 1e3:.3f} ms vs "
              f"{ref['leap_time'] * 1e3:.3f} ms")
    else:
        print(f"MuJoCo's dy_leap did not settle to {args.rel_tol:.0%} between halvings down to "
              f"dt = {args.min_dt:g} s")

    if args.contact_study:
        print()
        study = []
        for mu in (100.0, 10.0, 5.0, 2.0, 1.0):
            p = dataclasses.replace(params, contact=dataclasses.replace(params.contact, mu=mu))
            r = run_dynaclimb(p, args.leaps, engines[0], 1, label=f", mu = {mu:g}")
            study.append([r["engine"], r["step"], f"{r['per_leap']:.4g}", f"{r['dy_leap'] * 1e3:.4f}",
                          r["gait"]])
        for label, kw in CONTACT_STUDY:
            run = run_mujoco(params, dataclasses.replace(settings, **kw), args.leaps, args.transient)
            dy = (f"{run.dy_leap * 1e3:.4f} +- {run.dy_bound * 1e3:.3f}" if run.status == "completed"
                  else "-")
            study.append(["mujoco " + label.split(", dt")[0], "dt" + label.split(", dt")[1],
                          f"{run.per_leap:.4g}", dy, gait(run)])
        print("contact study: the exact model with finite friction, MuJoCo under other contact settings")
        print_table(["engine", "step / tolerance", "s / leap", "dy_leap (mm)", "gait"], study)


if __name__ == "__main__":
    main()
