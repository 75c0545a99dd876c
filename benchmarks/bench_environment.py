"""Benchmark (not a test): leaps per second of paper-sim in environments, beside the planes and MuJoCo.

In one process and one run, for paper-sim (``dynaclimb.simulate(p, leaps=N, record=False)``,
``p = dataclasses.replace(preset("paper-sim"), environment=...)``), best of ``--repeat`` (the
repeats go round all the rows in turn, so that a change of the shared machine's load falls on
every row alike):

* the parallel planes of ``[channel]`` (no environment) on the compiled engine and on the
  reference engine;
* the same planes written as an Environment (``Environment.parallel(d)``), reference;
* a 1,000-segment course (:func:`segment_course`, seeded): both walls at x = -/+ 0.04 m with
  random small slants (each segment tilted by up to ``SLANT`` rad, the wall kept within
  ``WANDER`` of its plane), a vertex every 1-2 mm over the climb, the first 5 cm plain;
* a 200-peg course (:func:`peg_course`, seeded): pegs of radius 2-5 mm on the walls (centre on
  the wall's line), sunk in them, and standing in the channel beside them, over the height the
  run climbs (the table says whether the run climbs through them);
* MuJoCo: the model of ``dynaclimb.export.mjcf.to_mjcf`` (walls as boxes, pegs as cylinders
  with an environment) stepped from Python as ``benchmarks/bench_mujoco.py`` does (one
  ``mj_step`` per call, the drive's three controls set before each, leaps counted at contact
  onsets on the wall opposite the previous one; a peg counts for the side of the body it
  touches), at ``--mujoco-step`` (2e-5 s, bench_engines.py's reference step), on the parallel
  channel (the planes; and the planes as an Environment, 4 boxes) and on both courses.

dynaclimb's compiled rows are the planes engine on the planes and the compiled scene engine
(``dynaclimb.simulation.compiled.scene``) on every Environment, the planes written as one
included; its environment rows are compared with both (the scene engine on the planes as
an Environment says what the walls' and pegs' geometry costs; the planes engine, what the
generality costs).  A run the scene engine hands to the reference says so in its row.

Columns: course, engine, leaps (simulated), wall s and cpu s (the process's CPU time; each the
best of the repeats), leaps / s (wall), the rate over the same engine's rate on the parallel
channel (the planes), the target beside it (an environment's rate at least ``TARGET`` = 50 % of
the planes'), the rate over MuJoCo's on the same course (each ratio on wall and on CPU time),
and the run's status with the height its CoM reached against the course's top.  Below the
table, where MuJoCo's step goes on each course (:func:`collision_cost`).  The numbers are
printed, never asserted.

``--profile`` adds a cProfile of one reference run on each course (outside the timings): the
functions with the most own time, the cumulative time of those in ``PROFILED``, and the gap
guards the run watches at mid-course (the features within its reach).
``--taper-check`` adds the MuJoCo cross-check on a tapered channel (:func:`taper_check`):
paper-sim with I_p = 6.8445e-5, MuJoCo at its converged step on the parallel channel (found by
``bench_mujoco.converge``), the spread of the per-leap dy between the two there, and the same
per-leap difference on a taper whose walls lean outward by ``--lean`` rad above y = 0.05 m.
``--taper-only`` runs that section alone.  ``tests/test_mujoco_environment.py`` asserts it.

With ``--numbers docs/numbers.json`` the ratios, the profile's and MuJoCo's costs, the taper
check's numbers and the printed tables (as blocks) go into that file, with this run's command
(``tools/docs_numbers.py``), for docs/benchmarks.md's "Environments".

Usage:  .venv/bin/python benchmarks/bench_environment.py [--leaps 150] [--repeat 3] [--seed 0]
        [--mujoco-step 2e-5] [--no-mujoco] [--plain] [--profile] [--quick]
        [--taper-check | --taper-only] [--taper-leaps 40] [--transient 20] [--lean 0.01]
        [--numbers docs/numbers.json]
"""

from __future__ import annotations

import argparse
import contextlib
import cProfile
import dataclasses
import datetime
import io
import math
import os
import platform
import pstats
import sys
import time
from pathlib import Path

try:
    import mujoco
except ImportError:  # one line, as the other MuJoCo benchmarks
    sys.exit("bench_environment: mujoco is not installed; install it with "
             ".venv/bin/pip install -e '.[bench]'")

import numpy as np

import bench_mujoco as bm

import dynaclimb
from dynaclimb import params as P
from dynaclimb.analysis.metrics import leap_table
from dynaclimb.environment import Environment
from dynaclimb.export import mjcf
from dynaclimb.model import kinematics as model
from dynaclimb.model.scene import uses_scene

TARGET = 0.5
"""An environment's leaps per second should be at least this fraction of the planes'."""

MUJOCO_STEP = 2e-5
"""MuJoCo's step (s) for the timings: bench_engines.py's REFERENCE_STEP."""

HALF = 0.04
"""Half-width (m) of paper-sim's channel (d = 0.08 m): where the courses' walls stand."""

SEGMENTS = 1000
"""Wall segments of the segment course, both walls together."""
SPACING = (1e-3, 2e-3)
"""Vertical spacing (m) of its vertices, uniform in this range."""
SLANT = 0.02
"""Largest tilt (rad) of one of its segments from the vertical."""
WANDER = 2e-4
"""Farthest (m) a wall of it strays from its plane x = -/+ HALF (a slant that would take it
farther is turned the other way)."""
PLAIN = 0.05
"""Height (m) of the plain (straight) bottom of the segment course, and of the taper."""

PEGS = 200
"""Pegs of the peg course."""
PEG_RADII = (2e-3, 5e-3)
PEG_BOTTOM = 0.08
"""Lowest peg height (m): clear of the body's start pose (y from 0 to L = 0.065 m)."""
PEG_TOP = 0.8
"""Highest peg height (m): about the climb of the default run (150 leaps of 5.3 mm)."""

TAPER_CASE = ["I_p=6.8445e-5"]
"""The taper check's case (with_overrides of paper-sim): bench_engines.py's case 2, whose
MuJoCo dy_leap settles (at 1.5625e-5 s) and whose gait is period-1 in both engines."""
DEFAULT_LEAN = 0.01
"""Outward lean (rad) of each taper wall: over the compared leaps 20-39 the width grows from
85 to 91 mm and dy by a quarter.  At 0.02 rad the width passes 100 mm at leap 31, and from
leap 32 on MuJoCo's per-leap dy scatters by up to 15 % about dynaclimb's (docs/benchmarks.md)."""
TAPER_LENGTH = 1.0
"""Length (m) of each taper wall's leaning segment (the wall goes on straight beyond it)."""
SETTLE_TOL = 0.01
FIRST_STEP = 1e-3
MUJOCO_FLOOR = 2e-6
"""The step search of the taper check: bench_mujoco.py's defaults."""

DEFAULTS = dict(leaps=150, repeat=3, taper_leaps=40, transient=20)
QUICK = dict(leaps=16, repeat=1, taper_leaps=30, transient=10)


# --------------------------------------------------------------------------- the courses

def segment_course(seed: int = 0, segments: int = SEGMENTS) -> Environment:
    """Both walls at x = -/+ HALF, straight up to PLAIN, then ``segments`` / 2 segments each
    of random height (SPACING) and slant (up to SLANT rad, within WANDER of the plane), then
    straight again (the last segment rises without end).  Seeded: the same seed, the same
    course."""
    rng = np.random.default_rng(seed)
    walls = []
    per_wall = segments // 2
    for side in (-1.0, 1.0):
        x0 = side * HALF
        pts = [(x0, -1.0), (x0, PLAIN)]
        x, y = x0, PLAIN
        for _ in range(per_wall - 3):  # + the plain bottom, the step back and the top: per_wall
            dy = float(rng.uniform(*SPACING))
            dx = dy * math.tan(float(rng.uniform(-SLANT, SLANT)))
            if abs(x + dx - x0) > WANDER:
                dx = -dx
            x, y = x + dx, y + dy
            pts.append((x, y))
        y += float(rng.uniform(*SPACING))
        pts += [(x0, y), (x0, y + 10.0)]
        walls.append(tuple(pts))
    return Environment(left_wall=walls[0], right_wall=walls[1],
                       name=f"{segments} segments, seed {seed}")


def segment_top(env: Environment) -> float:
    """Height (m) where the segment course's rough part ends."""
    return max(env.left_wall[-2][1], env.right_wall[-2][1])


def peg_course(seed: int = 0, n: int = PEGS, bottom: float = PEG_BOTTOM, top: float = PEG_TOP
               ) -> Environment:
    """``n`` pegs of radius in PEG_RADII at heights uniform in [bottom, top] beside the walls
    x = -/+ HALF (a wall drawn at random for each), a third of each kind:

    * on the wall: the centre within r / 4 of the wall's line (standing out by 3/4 to 5/4 r);
    * sunk in the wall: the centre 0.3 r to 0.8 r inside the solid (standing out by 0.2-0.7 r);
    * in the channel: the centre in the free space, 0.25 r to r from the wall (standing out
      by 1.25-2 r, still touching the wall).  Pegs free in the middle of the channel stop
      the robot: its body spans the channel, and its top edge wedges under them.
    """
    rng = np.random.default_rng(seed)
    pegs = []
    for k in range(n):
        side = float(rng.choice([-1.0, 1.0]))
        r = float(rng.uniform(*PEG_RADII))
        kind = k % 3
        if kind == 0:
            x = side * (HALF + float(rng.uniform(-0.25, 0.25)) * r)
        elif kind == 1:
            x = side * (HALF + float(rng.uniform(0.3, 0.8)) * r)
        else:
            x = side * (HALF - float(rng.uniform(0.25, 1.0)) * r)
        pegs.append((x, float(rng.uniform(bottom, top)), r))
    return Environment(left_wall=((-HALF, -1.0), (-HALF, 10.0)), right_wall=((HALF, -1.0), (HALF, 10.0)),
                       pegs=tuple(pegs), name=f"{n} pegs, seed {seed}")


def peg_top(env: Environment) -> float:
    """Height (m) of the top of the highest peg."""
    return max(y + r for _, y, r in env.pegs)


def taper(lean: float, d: float = 2 * HALF, start: float = PLAIN, length: float = TAPER_LENGTH
          ) -> Environment:
    """Walls straight at x = -/+ d/2 up to y = ``start``, then each leaning outward by ``lean``
    rad over ``length`` m (and on, straight, without end)."""
    h, dx, dy = 0.5 * d, length * math.sin(lean), length * math.cos(lean)
    return Environment(left_wall=((-h, -1.0), (-h, start), (-h - dx, start + dy)),
                       right_wall=((h, -1.0), (h, start), (h + dx, start + dy)),
                       name=f"taper {lean:g} rad")


# --------------------------------------------------------------------------- MuJoCo

def wall_x(wall, y):
    """x (m) of a polyline wall without ledges at heights ``y``, its end segments extended."""
    V = np.asarray(wall, dtype=float)
    y = np.asarray(y, dtype=float)
    x = np.interp(y, V[:, 1], V[:, 0])
    for (a, b), out in ((V[:2], y < V[0, 1]), (V[-2:], y > V[-1, 1])):
        x = np.where(out, a[0] + (b[0] - a[0]) / (b[1] - a[1]) * (y - a[1]), x)
    return x


def environment_sides(m: mujoco.MjModel) -> bm.SideRule:
    """The contact-side rule of any exported model (``bench_mujoco.SideRule``): a wall geom
    is ``wall_left``/``wall_right`` (the planes) or ``wall_left_<i>``/``wall_right_<i>`` (an
    environment's boxes); a peg counts for the side of the body it touches (the contact
    point left or right of the body's centre), as dynaclimb's events name it."""
    centre = m.geom("body_box").id
    side_of: dict[int, int] = {}  # geom -> 0 left wall, 1 right wall, -1 a peg
    for g in range(m.ngeom):
        name = m.geom(g).name
        if name.startswith("wall_left"):
            side_of[g] = 0
        elif name.startswith("wall_right"):
            side_of[g] = 1
        elif name.startswith("peg_"):
            side_of[g] = -1

    def sides(d: mujoco.MjData) -> int:
        now = 0
        con, cx = d.contact, None
        for i in range(d.ncon):
            w = side_of.get(int(con.geom1[i]), side_of.get(int(con.geom2[i])))
            if w is None:
                continue
            if w < 0:
                if cx is None:  # the body's centre x (m), once a step
                    cx = float(d.geom_xpos[centre][0])
                w = 0 if con.pos[i][0] < cx else 1
            now |= 1 << w
        return now

    return sides


def environment_channel(params: P.ClimberParams, z: np.ndarray) -> tuple:
    """x (m) of the left and the right wall at heights ``z`` (m): the environment's walls
    (:func:`wall_x`), or the planes without one."""
    env = params.environment
    if env is None:
        return bm.plane_channel(params, z)
    return wall_x(env.left_wall, z), wall_x(env.right_wall, z)


def run_mujoco(params: P.ClimberParams, settings: mjcf.MjcfSettings, leaps: int, transient: int = 0
               ) -> bm.MjRun:
    """``bench_mujoco.run_mujoco`` for any exported model, with or without an environment:
    the walls' and pegs' sides from :func:`environment_sides`, the channel's walls from
    :func:`environment_channel`."""
    return bm.run_mujoco(params, settings, leaps, transient, sides=environment_sides,
                         channel=environment_channel)


def collision_cost(params: P.ClimberParams, settings: mjcf.MjcfSettings, calls: int = 2000
                   ) -> dict[str, float]:
    """Where MuJoCo's step goes on a course, from its start pose: us per ``mj_step``, per step
    with contacts disabled (``mjDSBL_CONTACT``: no collision, no contact constraints), per
    ``mj_collision`` and per ``mj_kinematics`` (which places every geom, the static ones too),
    with the model's contact pairs and geoms."""
    m = mujoco.MjModel.from_xml_string(mjcf.to_mjcf(params, settings))
    d = mujoco.MjData(m)

    def per_call(fn) -> float:
        mujoco.mj_resetDataKeyframe(m, d, m.key("start").id)
        mujoco.mj_forward(m, d)
        t0 = time.perf_counter()
        for _ in range(calls):
            fn(m, d)
        return (time.perf_counter() - t0) / calls * 1e6

    out = dict(pairs=m.npair, geoms=m.ngeom, step=per_call(mujoco.mj_step),
               collision=per_call(mujoco.mj_collision), kinematics=per_call(mujoco.mj_kinematics))
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    out["step_no_contact"] = per_call(mujoco.mj_step)
    m.opt.disableflags &= ~int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    return out


# --------------------------------------------------------------------------- the timings

@dataclasses.dataclass
class Row:
    course: str
    engine: str
    leaps: int = 0
    wall: float = math.nan
    cpu: float = math.nan
    status: str = ""
    climb: str = ""
    note: str = ""
    key: str = ""
    y_end: float = math.nan
    """The CoM's height (m) at the run's last impact."""

    @property
    def rate(self) -> float:
        """Leaps per wall-clock second."""
        return self.leaps / self.wall if self.leaps and self.wall > 0 else math.nan

    @property
    def cpu_rate(self) -> float:
        """Leaps per second of the process's CPU time (what the load of other processes on
        the shared cores does not stretch)."""
        return self.leaps / self.cpu if self.leaps and self.cpu > 0 else math.nan


def climb_text(y_end: float, top: float | None) -> str:
    """'CoM 0.822 m, top 0.816 m: through' (the CoM's height at the last impact, the course's
    top, and whether the run climbed past it; 'not through' when not)."""
    if not math.isfinite(y_end):
        return ""
    if top is None:
        return f"CoM {y_end:.3f} m"
    return f"CoM {y_end:.3f} m, top {top:.3f} m: {'through' if y_end > top else 'not through'}"


def dynaclimb_once(course: str, p: P.ClimberParams, engine: str, leaps: int, top: float | None
                   ) -> Row:
    """One timed ``simulate(record=False)``; the compiled engine's rows name which of its two
    engines ran (planes, or scene for an Environment)."""
    t0, c0 = time.perf_counter(), time.process_time()
    traj = dynaclimb.simulate(p, leaps=leaps, record=False, engine=engine)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    y_end = float(model.com(np.array(traj.events[-1].q_after), p.robot)[1]) if traj.events else math.nan
    ran = traj.stats.get("engine", engine)
    if ran == "compiled":
        ran = "compiled scene" if uses_scene(p) else "compiled planes"
    note = traj.stats.get("fallback_reason", "")
    return Row(course, ran, int(traj.stats.get("leaps", 0)), wall, cpu, traj.status.value,
               climb_text(y_end, top), y_end=y_end, note=note)


def mujoco_once(course: str, p: P.ClimberParams, leaps: int, step: float, top: float | None) -> Row:
    """One MuJoCo run at ``step``, timed over its stepping loop."""
    settings = mjcf.MjcfSettings(timestep=step)
    run = run_mujoco(p, settings, leaps)
    y_end = run.impacts[-1][2] if run.impacts else math.nan
    return Row(course, f"MuJoCo {settings.integrator}, dt {step:g} s", run.leaps, run.wall, run.cpu,
               f"{run.status}, {bm.gait(run)}" if run.status == "completed" else run.status,
               climb_text(y_end, top), y_end=y_end)


def courses(seed: int) -> list[tuple[str, P.ClimberParams, float | None, str]]:
    """(name, params, top or None, MuJoCo key) of each course, paper-sim in it."""
    p = P.preset("paper-sim")
    seg, pegs = segment_course(seed), peg_course(seed)
    return [("parallel planes", p, None, "planes"),
            ("planes as an Environment", dataclasses.replace(p, environment=Environment.parallel(
                p.channel.d)), None, "planes-env"),
            (seg.name, dataclasses.replace(p, environment=seg), segment_top(seg), "segments"),
            (pegs.name, dataclasses.replace(p, environment=pegs), peg_top(pegs), "pegs")]


def measure(args, log) -> tuple[list[Row], dict[str, Row]]:
    """Every row, best of ``--repeat``.  The repeats go round the rows in turn (round 1 of
    every row, then round 2, ...), so that a change in the shared machine's load falls on all
    rows alike rather than on the rows measured while it lasts."""
    jobs = []
    for name, p, top, key in courses(args.seed):
        for engine in ("compiled", "reference"):
            jobs.append((key, f"{name}: dynaclimb {engine}",
                         lambda name=name, p=p, engine=engine, top=top:
                         dynaclimb_once(name, p, engine, args.leaps, top)))
        if not args.no_mujoco:
            jobs.append((key, f"{name}: MuJoCo at {args.mujoco_step:g} s",
                         lambda name=name, p=p, top=top:
                         mujoco_once(name, p, args.leaps, args.mujoco_step, top)))
    best: list[Row | None] = [None] * len(jobs)
    for round_ in range(1, args.repeat + 1):
        for i, (key, label, once) in enumerate(jobs):
            row = dataclasses.replace(once(), key=key)
            log(f"round {round_}/{args.repeat}, {label}: {row.status}, {row.wall:.3f} s")
            if best[i] is None:
                best[i] = row
            elif row.wall < best[i].wall or row.cpu < best[i].cpu:
                best[i] = dataclasses.replace(best[i], wall=min(row.wall, best[i].wall),
                                              cpu=min(row.cpu, best[i].cpu))
    rows = [r for r in best if r is not None]
    mj = {r.key: r for r in rows if r.engine.startswith("MuJoCo")}
    return rows, mj


def _rate(x: float) -> str:
    return "-" if not math.isfinite(x) else f"{x:,.0f}" if x >= 100 else f"{x:.3g}"


def table(rows: list[Row], mj: dict[str, Row]) -> tuple[list[str], list[list[str]], list[str]]:
    """Header, cells and notes.  The planes' row of each engine is its parallel-channel rate;
    each ratio is given on wall-clock time and on CPU time ("wall / cpu")."""
    planes = {r.engine: (r.rate, r.cpu_rate) for r in rows if r.key == "planes"}
    # the scene engine's parallel channel is the planes written as an Environment
    planes.update({r.engine: (r.rate, r.cpu_rate) for r in rows
                   if r.key == "planes-env" and r.engine == "compiled scene"})
    header = ["course", "engine", "leaps", "wall s (best)", "cpu s (best)", "leaps / s",
              "x parallel, wall / cpu", f"target >= {TARGET:.0%}", "x MuJoCo, wall / cpu",
              "status, climb"]
    cells, notes = [], []
    for r in rows:
        if r.status == "not covered":
            notes.append(f"{r.course}, compiled engine: {r.note}")
            cells.append([r.course, r.engine, "-", "-", "-", "-", "-", "-", "-",
                          f"not covered (note {len(notes)})"])
            continue
        base, base_cpu = planes.get(r.engine, (math.nan, math.nan))
        if r.key == "planes" or (r.key == "planes-env" and r.engine == "compiled scene"):
            par_text, target = "1", ""
        else:
            x, xc = r.rate / base, r.cpu_rate / base_cpu
            par_text = f"{x:.2f} / {xc:.2f}"
            target = " / ".join("met" if v >= TARGET else "missed" for v in (x, xc))
        ref = mj.get(r.key)
        x_mj = (f"{r.rate / ref.rate:.3g} / {r.cpu_rate / ref.cpu_rate:.3g}"
                if ref is not None and math.isfinite(ref.rate) else "-")
        cells.append([r.course, r.engine, str(r.leaps), f"{r.wall:.3f}", f"{r.cpu:.3f}", _rate(r.rate),
                      par_text, target, x_mj, ", ".join(x for x in (r.status, r.climb) if x)])
    return header, cells, notes


def print_table(header, cells, title: str, plain: bool) -> None:
    text = {0, 1, 7, len(header) - 1}
    if not plain:
        try:
            from rich.console import Console
            from rich.table import Table
        except ImportError:
            plain = True
    if plain:
        print(title)
        bm.print_table(header, cells, text_columns=2, trailing_text=1)
        return
    t = Table(title=title)
    for i, h in enumerate(header):
        t.add_column(h, justify="left" if i in text else "right")
    for r in cells:
        t.add_row(*r)
    Console(width=260).print(t)


# --------------------------------------------------------------------------- the profile

PROFILED = (("solve_ivp", "the integration, events included"),
            ("rhs", "the vector field"),
            ("g_gap", "the gap guards, as solve_ivp's event functions"),
            ("_first_dip", "the dip scan of the gap guards between steps"))
"""Functions whose cumulative time the profile prints, and what they are."""


def profile(args) -> dict[str, dict]:
    """cProfile of one reference run on each course, and the gap guards it watches at
    mid-course; returns {course key: {"guards" (on the scene path), "wall", "nfev", and the
    cumulative seconds and calls of each of PROFILED}}."""
    from dynaclimb.model.scene import scene_of, uses_scene

    out: dict[str, dict] = {}
    for name, p, _, key in courses(args.seed):
        scene = scene_of(p)
        y_mid = 0.5 * (PLAIN + PEG_TOP)
        reach = scene.size + scene.rescan + scene.cap
        out[key] = {}
        if uses_scene(p):
            out[key]["guards"] = len(scene.near_features(np.array([0.0, y_mid, 0.0, 0.0])))
        watched = (f"{len(scene.near_features(np.array([0.0, y_mid, 0.0, 0.0])))} (the walls' corner "
                   f"gaps, the convex vertices and pegs within {reach:.3f} m)" if uses_scene(p)
                   else "the planes' 8 corner gaps (the plane path, no scene)")
        pr = cProfile.Profile()
        t0 = time.perf_counter()
        pr.enable()
        traj = dynaclimb.simulate(p, leaps=args.leaps, record=False, engine="reference")
        pr.disable()
        wall = time.perf_counter() - t0
        out[key].update(wall=wall, nfev=int(traj.stats.get("nfev", 0)))
        print(f"cProfile, {name}, reference, {traj.stats['leaps']} leaps in {wall:.2f} s "
              f"(under the profiler), nfev {traj.stats.get('nfev', 0)}; gap guards watched at "
              f"y = {y_mid:g} m: {watched}")
        stats = pstats.Stats(pr)
        total = sum(v[2] for v in stats.stats.values())
        top = sorted(stats.stats.items(), key=lambda kv: -kv[1][2])[:8]
        for (filename, line, func), (_, ncalls, tottime, cumtime, _) in top:
            where = filename.split("/src/")[-1].split("site-packages/")[-1]
            print(f"  {tottime:7.2f} s own ({tottime / total:5.1%}), {cumtime:7.2f} s cum, "
                  f"{ncalls:>8} calls  {where}:{line} {func}")
        for func, what in PROFILED:
            found = [(v[1], v[3]) for k, v in stats.stats.items() if k[2] == func]
            if found:
                cum, calls = sum(c for _, c in found), sum(n for n, _ in found)
                out[key][func] = (cum, calls)
                print(f"  cumulative: {func} ({what}): {cum:.2f} s, {calls} calls")
        print()
    return out


# --------------------------------------------------------------------------- the taper check

def taper_check(leaps: int = 40, transient: int = 20, lean: float = DEFAULT_LEAN, log=print) -> dict:
    """The MuJoCo cross-check on a taper: per-leap dy of dynaclimb and MuJoCo, the spread
    between them on the parallel channel, and their difference on the taper.

    paper-sim with I_p = 6.8445e-5 (TAPER_CASE).  MuJoCo's step is the one
    ``bench_mujoco.converge`` settles on for the parallel channel (halving from 1e-3 s until
    dy_leap moves less than 1 %); both MuJoCo runs use it.  Leap k's dy is the CoM height
    gain from impact k to impact k + 1 (dynaclimb: ``metrics.leap_table(traj)["dy"]``;
    MuJoCo: contact onsets on the opposite wall).  Over the leaps from ``transient`` on,
    rel_k = dy_MuJoCo,k / dy_dynaclimb,k - 1.  The spread is max |rel_k| on the parallel
    channel; the law: max |rel_k| on the taper, over the same leaps, is within it.  Relative,
    because the taper changes dy (it grows with the width) and MuJoCo's per-leap scatter
    grows with it.  Returns the per-leap arrays, the spread, the taper's largest difference,
    and whether the law holds (``ok``); ``step`` None when MuJoCo never settled.
    """
    p = P.with_overrides(P.preset("paper-sim"), TAPER_CASE)
    pt = dataclasses.replace(p, environment=taper(lean, p.channel.d))
    runs, conv = bm.converge(p, mjcf.MjcfSettings(), leaps, transient, FIRST_STEP, MUJOCO_FLOOR,
                             SETTLE_TOL, log=log)
    out = dict(case=", ".join(["paper-sim"] + TAPER_CASE), lean=lean, leaps=leaps, transient=transient,
               step=None, ok=False, searched=[(r.timestep, r.status, r.dy_leap) for r in runs])
    if conv is None:
        return out
    settings = dataclasses.replace(mjcf.MjcfSettings(), timestep=conv.timestep)
    mj_taper = run_mujoco(pt, settings, leaps, transient)
    log(f"  mujoco taper dt = {conv.timestep:.4g} s: {mj_taper.status}, {mj_taper.leaps} leaps")
    dc_par = dynaclimb.simulate(p, leaps=leaps, record=False)
    dc_taper = dynaclimb.simulate(pt, leaps=leaps, record=False)
    n = min(leaps, len(conv.dys), len(mj_taper.dys))
    a_par = leap_table(dc_par)["dy"].to_numpy()[:n]
    a_tap = leap_table(dc_taper)["dy"].to_numpy()[:n]
    n = min(n, len(a_par), len(a_tap))
    a_par, a_tap = a_par[:n], a_tap[:n]
    m_par, m_tap = np.array(conv.dys[:n]), np.array(mj_taper.dys[:n])
    window = slice(transient, n)
    rel_par, rel_tap = m_par / a_par - 1.0, m_tap / a_tap - 1.0
    heights = [model.com(np.array(e.q_after), p.robot)[1] for e in dc_taper.events]
    y_last = max(heights) if heights else math.nan
    first = next((e for e in dc_taper.events if e.kind == "impact"), None)
    y_open = (model.com(np.array(first.q_after), p.robot)[1] + np.concatenate([[0.0], np.cumsum(a_tap)[:-1]])
              if first is not None else np.full(n, math.nan))
    widths = np.array([pt.environment.width_at(float(y)) for y in y_open])
    spread = float(np.max(np.abs(rel_par[window]))) if n > transient else math.nan
    worst = float(np.max(np.abs(rel_tap[window]))) if n > transient else math.nan
    out.update(step=conv.timestep, n=n, dy_par=a_par, dy_tap=a_tap, mj_par=m_par, mj_tap=m_tap,
               rel_par=rel_par, rel_tap=rel_tap, spread=spread, worst=worst,
               abs_spread=float(np.max(np.abs((m_par - a_par)[window]))) if n > transient else math.nan,
               abs_worst=float(np.max(np.abs((m_tap - a_tap)[window]))) if n > transient else math.nan,
               mean_par=float(np.mean(rel_par[window])) if n > transient else math.nan,
               mean_tap=float(np.mean(rel_tap[window])) if n > transient else math.nan,
               statuses=(dc_par.status.value, dc_taper.status.value, conv.status, mj_taper.status),
               width_end=float(pt.environment.width_at(y_last)), widths=widths,
               ok=bool(n >= leaps and worst <= spread and mj_taper.status == "completed"
                       and dc_taper.status.value == "completed"))
    return out


def print_taper(res: dict) -> None:
    print(f"Taper check: {res['case']}, walls leaning outward by {res['lean']:g} rad above "
          f"y = {PLAIN:g} m (over {TAPER_LENGTH:g} m), {res['leaps']} leaps, the leaps from "
          f"{res['transient']} on compared")
    if res["step"] is None:
        print("MuJoCo's dy_leap never settled on the parallel channel: "
              + ", ".join(f"{s:.4g} s {st}" for s, st, _ in res["searched"]))
        return
    print(f"MuJoCo step: {res['step']:.6g} s (bench_mujoco.converge on the parallel channel, from "
          f"{FIRST_STEP:g} s, settled to {SETTLE_TOL:.0%}); runs: dynaclimb parallel "
          f"{res['statuses'][0]}, taper {res['statuses'][1]}; MuJoCo parallel {res['statuses'][2]}, "
          f"taper {res['statuses'][3]}; taper width at the run's highest impact "
          f"{res['width_end'] * 1e3:.2f} mm")
    header = ["leap", "parallel: dynaclimb dy mm", "MuJoCo dy mm", "rel", "taper: width mm",
              "dynaclimb dy mm", "MuJoCo dy mm", "rel", ""]
    cells = []
    for k in range(res["n"]):
        mark = "compared" if k >= res["transient"] else ""
        cells.append([str(k), f"{res['dy_par'][k] * 1e3:.3f}", f"{res['mj_par'][k] * 1e3:.3f}",
                      f"{res['rel_par'][k]:+.2%}", f"{res['widths'][k] * 1e3:.2f}",
                      f"{res['dy_tap'][k] * 1e3:.3f}",
                      f"{res['mj_tap'][k] * 1e3:.3f}", f"{res['rel_tap'][k]:+.2%}", mark])
    bm.print_table(header, cells, text_columns=1, trailing_text=1)
    print(f"parallel channel: spread max |rel| = {res['spread']:.2%} (mean rel {res['mean_par']:+.2%}; "
          f"max |dy_MuJoCo - dy_dynaclimb| = {res['abs_spread'] * 1e3:.3f} mm)")
    print(f"taper:            max |rel| = {res['worst']:.2%} (mean rel {res['mean_tap']:+.2%}; "
          f"max |dy_MuJoCo - dy_dynaclimb| = {res['abs_worst'] * 1e3:.3f} mm)")
    print(f"law (taper within the parallel channel's spread): {'holds' if res['ok'] else 'FAILS'}")


# --------------------------------------------------------------------------- main

class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # one line, not usage + message
        sys.exit(f"bench_environment: {message}; see --help")


def parse(argv: list[str] | None) -> argparse.Namespace:
    ap = Parser(description=__doc__.splitlines()[0])
    ap.add_argument("--leaps", type=int, help=f"leaps per timed run (default {DEFAULTS['leaps']})")
    ap.add_argument("--repeat", type=int, help="runs per row, the best counts "
                    f"(default {DEFAULTS['repeat']})")
    ap.add_argument("--seed", type=int, default=0, help="seed of both courses (default 0)")
    ap.add_argument("--mujoco-step", type=float, default=MUJOCO_STEP,
                    help=f"MuJoCo's step for the timings (s, default {MUJOCO_STEP:g})")
    ap.add_argument("--no-mujoco", action="store_true", help="time dynaclimb only")
    ap.add_argument("--plain", action="store_true", help="plain-text table instead of rich")
    ap.add_argument("--profile", action="store_true",
                    help="also: cProfile of one reference run per course")
    ap.add_argument("--taper-check", action="store_true", help="also: the MuJoCo cross-check on a taper")
    ap.add_argument("--taper-only", action="store_true", help="the taper check alone")
    ap.add_argument("--taper-leaps", type=int, help="leaps of the taper check's runs "
                    f"(default {DEFAULTS['taper_leaps']})")
    ap.add_argument("--transient", type=int, help="leaps the taper check leaves out before it "
                    f"compares (default {DEFAULTS['transient']})")
    ap.add_argument("--lean", type=float, default=DEFAULT_LEAN,
                    help=f"outward lean of each taper wall (rad, default {DEFAULT_LEAN:g})")
    ap.add_argument("--numbers", type=Path, default=None, help="write the numbers and tables "
                    "docs/benchmarks.md quotes into this file (docs/numbers.json)")
    ap.add_argument("--quick", action="store_true", help="smoke settings: " + ", ".join(
        f"--{k.replace('_', '-')} {v}" for k, v in QUICK.items()) + " (given options win)")
    args = ap.parse_args(argv)
    for key, value in (QUICK if args.quick else DEFAULTS).items():
        if getattr(args, key) is None:
            setattr(args, key, value)
    if args.leaps < 2 or args.repeat < 1:
        ap.error(f"--leaps {args.leaps} / --repeat {args.repeat} out of range; allowed: >= 2 / >= 1")
    if not 0 < args.mujoco_step <= 1e-3:
        ap.error(f"--mujoco-step {args.mujoco_step:g} is out of range; allowed: > 0 and <= 1e-3 s")
    if not 0 <= args.transient < args.taper_leaps:
        ap.error(f"--transient {args.transient} is out of range; allowed: 0 <= transient < "
                 f"--taper-leaps ({args.taper_leaps})")
    if not 0 < args.lean < 0.2:
        ap.error(f"--lean {args.lean:g} is out of range; allowed: 0 < lean < 0.2 rad")
    if args.numbers is not None and (problem := _docs_numbers().path_problem(args.numbers)):
        ap.error(problem)
    return args


def machine() -> str:
    cpu = platform.machine()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), cpu)
    except OSError:
        pass
    nproc = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    la = " ".join(f"{x:.2f}" for x in os.getloadavg())
    return (f"date {datetime.date.today().isoformat()}; nproc = {nproc} ({cpu}); load average "
            f"(1, 5, 15 min) {la}; python {platform.python_version()}, numpy {np.__version__}, "
            f"mujoco {mujoco.__version__}")


def captured(fn, *a, **kw) -> tuple[object, str]:
    """(fn's result, what it printed); the printed text also goes to stdout."""
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        result = fn(*a, **kw)
    sys.stdout.write(buf.getvalue())
    return result, buf.getvalue()


def _docs_numbers():
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
    import docs_numbers
    return docs_numbers


def taper_tag(lean: float) -> str:
    """The numbers' and block's name of a taper check: "taper" at the default lean, else
    "taper_0_02" (lean 0.02 rad), so that a second check does not overwrite the first."""
    return "taper" if lean == DEFAULT_LEAN else "taper_" + f"{lean:g}".replace(".", "_").replace("-", "m")


def write_numbers(path: Path, command: str, rows: list[Row] | None, mj: dict[str, Row] | None,
                  profiled: dict[str, dict], costs: dict[str, dict], taper_res: dict | None,
                  blocks: dict[str, str]) -> None:
    """The numbers and blocks docs/benchmarks.md quotes, with this run's command, into ``path``
    (tools/docs_numbers.py: measured numbers; blocks as the other measured blocks)."""
    dn = _docs_numbers()
    numbers: dict[str, tuple[str, str]] = {}
    if rows is not None:
        planes = {r.engine: (r.rate, r.cpu_rate) for r in rows if r.key == "planes"}
        # the scene engine's parallel channel is the planes written as an Environment
        planes.update({r.engine: (r.rate, r.cpu_rate) for r in rows
                       if r.key == "planes-env" and r.engine == "compiled scene"})
        for r in rows:
            if r.status == "not covered":
                continue
            engine = "mujoco" if r.engine.startswith("MuJoCo") else r.engine.replace(" ", "_")
            course = r.key.replace("-", "_")
            numbers[f"{engine}.{course}.com_end"] = (
                f"{r.y_end:.2f} m", f"{r.course}, {r.engine}: the CoM's height at the last impact")
            numbers[f"{engine}.{course}.leaps_per_s"] = (
                f"{r.rate:,.0f}" if r.rate >= 100 else f"{r.rate:.3g}", f"{r.course}, {r.engine}: leaps / s")
            if r.key != "planes" and not (r.key == "planes-env" and r.engine == "compiled scene"):
                base, base_cpu = planes[r.engine]
                numbers[f"{engine}.{course}.x_parallel"] = (
                    f"{r.rate / base:.2f}", f"{r.course}, {r.engine}: leaps / s over the "
                    "same engine's on the parallel planes (wall-clock)")
                numbers[f"{engine}.{course}.x_parallel_cpu"] = (
                    f"{r.cpu_rate / base_cpu:.2f}", f"{r.course}, {r.engine}: leaps per CPU second "
                    "over the same engine's on the parallel planes")
            ref = (mj or {}).get(r.key)
            if ref is not None and engine != "mujoco":
                numbers[f"{engine}.{course}.x_mujoco"] = (
                    f"{r.rate / ref.rate:.3g}", f"{r.course}, {r.engine}: leaps / s over MuJoCo's")
                numbers[f"{engine}.{course}.x_mujoco_cpu"] = (
                    f"{r.cpu_rate / ref.cpu_rate:.3g}", f"{r.course}, {r.engine}: leaps per CPU "
                    "second over MuJoCo's")
    for course, prof in profiled.items():
        key = course.replace("-", "_")
        if "guards" in prof:
            numbers[f"guards.{key}"] = (str(prof["guards"]), f"gap guards at mid-course, {course}")
        numbers[f"profile.{key}.wall"] = (f"{prof['wall']:.2f} s", f"cProfile, {course}: wall time")
        numbers[f"profile.{key}.nfev"] = (f"{prof['nfev']:,}", f"cProfile, {course}: nfev")
        for func, _ in PROFILED:
            if func in prof:
                cum, calls = prof[func]
                numbers[f"profile.{key}.{func.strip('_')}"] = (f"{cum:.2f} s", f"cProfile, {course}: "
                                                               f"cumulative s of {func}")
                numbers[f"profile.{key}.{func.strip('_')}_calls"] = (f"{calls:,}", f"cProfile, {course}: "
                                                                     f"calls of {func}")
    for course, c in costs.items():
        key = course.replace("-", "_")
        for field in ("step", "step_no_contact", "collision", "kinematics"):
            numbers[f"mujoco_cost.{key}.{field}"] = (f"{c[field]:.1f} us", f"MuJoCo, {course}: us per "
                                                     f"call ({field})")
        for field in ("pairs", "geoms"):
            numbers[f"mujoco_cost.{key}.{field}"] = (f"{c[field]:,}", f"MuJoCo, {course}: {field}")
    if taper_res is not None and taper_res.get("step") is not None:
        t = taper_res
        for key, value, what in (
                ("spread", f"{t['spread'] * 100:.2f} %", "parallel channel: max |rel| per-leap dy"),
                ("worst", f"{t['worst'] * 100:.2f} %", "taper: max |rel| per-leap dy"),
                ("mean_par", f"{t['mean_par'] * 100:+.2f} %", "parallel channel: mean rel per-leap dy"),
                ("mean_tap", f"{t['mean_tap'] * 100:+.2f} %", "taper: mean rel per-leap dy"),
                ("abs_spread", f"{t['abs_spread'] * 1e3:.3f} mm", "parallel: max |d dy| per leap"),
                ("abs_worst", f"{t['abs_worst'] * 1e3:.3f} mm", "taper: max |d dy| per leap"),
                ("step", f"{t['step']:.6g} s", "MuJoCo's settled step on the parallel channel"),
                ("law", "holds" if t["ok"] else "fails", "the taper within the parallel spread"),
                ("lean", f"{t['lean']:g} rad", "outward lean of each taper wall (a setting)")):
            numbers[f"{taper_tag(t['lean'])}.{key}"] = (value, what)
        k0, k1 = t["transient"], t["n"] - 1
        beyond = [k for k in range(k0, t["n"]) if abs(t["rel_tap"][k]) > t["spread"]]
        for key, value, what in (
                ("width_first", f"{t['widths'][k0] * 1e3:.1f} mm", f"taper width at leap {k0}"),
                ("width_last", f"{t['widths'][k1] * 1e3:.1f} mm", f"taper width at leap {k1}"),
                ("dy_first", f"{t['dy_tap'][k0] * 1e3:.2f} mm", f"dynaclimb's taper dy at leap {k0}"),
                ("dy_last", f"{t['dy_tap'][k1] * 1e3:.2f} mm", f"dynaclimb's taper dy at leap {k1}"),
                ("dy_par", f"{t['dy_par'][k1] * 1e3:.2f} mm", f"dynaclimb's parallel dy at leap {k1}"),
                ("first_beyond", str(beyond[0]) if beyond else "none",
                 "first compared leap whose |rel| exceeds the spread"),
                ("width_beyond", f"{t['widths'][beyond[0]] * 1e3:.1f} mm" if beyond else "-",
                 "taper width at that leap"),
                ("worst_after", f"{max(abs(t['rel_tap'][k]) for k in beyond) * 100:.1f} %" if beyond else "-",
                 "largest |rel| from that leap on")):
            numbers[f"{taper_tag(t['lean'])}.{key}"] = (value, what)
    for key, (text, what) in numbers.items():
        dn.record(path, f"bench_environment.{key}", text, f"{command}: {what}")
    data = dn.load(path)
    data.setdefault("blocks", {})
    for name, text in blocks.items():
        data["blocks"][f"bench_environment.{name}"] = {
            "text": text.strip("\n") + "\n", "kind": "measured", "source": command,
            "date": datetime.date.today().isoformat(), "machine": dn.machine()}
    dn.save(data, path)


def main(argv: list[str] | None = None) -> None:
    args = parse(argv)
    command = "benchmarks/bench_environment.py " + " ".join(sys.argv[1:] if argv is None else argv)

    def log(msg: str) -> None:
        print(msg.strip(), file=sys.stderr, flush=True)

    t_start = time.perf_counter()
    blocks: dict[str, str] = {}
    rows = mj = taper_res = None
    profiled: dict[str, dict] = {}
    costs: dict[str, dict] = {}
    head = f"$ {command.strip()}\nbench_environment: {machine()}\n"
    print(head, end="")
    if not args.taper_only:
        p = P.preset("paper-sim")
        dynaclimb.simulate(p, leaps=2, record=False, engine="compiled")  # warm-up, outside timings
        dynaclimb.simulate(p, leaps=1, record=False, engine="reference")
        rows, mj = measure(args, log)
        header, cells, notes = table(rows, mj)
        title = (f"paper-sim, simulate(p, leaps={args.leaps}, record=False), best of {args.repeat} "
                 f"(rounds in turn); MuJoCo at {args.mujoco_step:g} s; seed {args.seed}")
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            print_table(header, cells, title, True)
        if args.plain:
            sys.stdout.write(buf.getvalue())
        else:
            print_table(header, cells, title, False)

        def tail() -> None:
            for i, note in enumerate(notes, start=1):
                print(f"note {i}: {note}")
            if not args.no_mujoco:
                print("Where MuJoCo's step goes (from the start pose, 2000 calls each, us per call):")
                for name, p_course, _, key in courses(args.seed):
                    c = collision_cost(p_course, mjcf.MjcfSettings(timestep=args.mujoco_step))
                    costs[key] = c
                    print(f"  {name}: {c['pairs']} contact pairs, {c['geoms']} geoms: mj_step "
                          f"{c['step']:.1f}, with contacts disabled {c['step_no_contact']:.1f}; "
                          f"mj_collision {c['collision']:.1f}, mj_kinematics {c['kinematics']:.1f}")

        _, text = captured(tail)
        blocks["table"] = head + buf.getvalue() + text
        print()
        if args.profile:
            profiled, blocks["profile"] = captured(profile, args)
    if args.taper_check or args.taper_only:
        taper_res = taper_check(args.taper_leaps, args.transient, args.lean, log=log)
        _, blocks[taper_tag(args.lean)] = captured(print_taper, taper_res)
    elapsed = time.perf_counter() - t_start
    print(f"whole run: {elapsed:.0f} s ({elapsed / 60:.1f} min)")
    if args.numbers is not None:
        write_numbers(args.numbers, command.strip(), rows, mj, profiled, costs, taper_res, blocks)


if __name__ == "__main__":
    main()
