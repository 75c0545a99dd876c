"""The paper's open-loop gait in environments: tapered channels, ledges and random pegs.

paper-sim's robot, with its drive unchanged (phi = A sin(omega t), no feedback), is run
from its default start (released from rest, hinge at the origin) in

1. tapers: the plain channel (d = 0.08 m) up to y = 0.05 m, then each wall leaning by a
   half-angle from -3 to +3 degrees (negative narrows) over 0.3 m of height, straight
   above (``generators.taper``);
2. ledges: the plain channel up to y = 0.12 m, where both walls step inward (positive) or
   outward (negative) by -10 .. +10 mm along a horizontal ledge (``generators.steps``,
   one step each);
3. random pegs: ``courses.course("pegs", tier, seed)`` for the three tiers, ``--seeds``
   seeds each;
4. plain channels of other widths, from rest (the compiled engine), as a reference for
   what the width alone does.

For every run it records the status, the leaps completed, the climb (the CoM's height
gain, start to end), the mean height gain per leap over the last 10 leaps and the
channel width where the run ended; for every failure where it happened (the feature, its
height, the body's feature touching it) and why, read from the event log and the contact
modes.  It writes ``docs/environment-study.md`` and the figures ``docs/img/env-study-*.png``::

    .venv/bin/python examples/environment_study.py                # about 5 min on 2 cores
    .venv/bin/python examples/environment_study.py --leaps 40 --seeds 10 --workers 2 --out docs

``--out DIR`` writes ``DIR/environment-study.md`` and ``DIR/img/``; ``--records FILE`` also
writes every run's record (the measurements above, the last events, the contacts) as
JSON.  The runs go to a process pool (``--workers``); a run that raises is a failure row
with its one-line message, never the end of the study.  Nothing is tuned: every run is
paper-sim with one environment.  :func:`run_study` is the same from Python, with the
swept values as arguments (the tests run it on a tiny configuration).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import re
import sys
import time
import traceback
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
COMMAND = ".venv/bin/python examples/environment_study.py"
PAGE = "environment-study.md"

D = 0.08
"""The plain channel's width (m): paper-sim's channel.d."""
TAPER_Y0, TAPER_LENGTH = 0.05, 0.3
"""Height (m) where the taper starts, and the height (m) it leans over before the walls
rise straight again."""
STEP_Y0 = 0.12
"""Height (m) of the ledge: the plain channel's steady gait has settled before the body's
top reaches it (about 10 leaps)."""
ANGLES_DEG = tuple(float(a) for a in np.linspace(-3.0, 3.0, 13))
STEPS_MM = tuple(float(s) for s in np.linspace(-10.0, 10.0, 11))
WIDTHS_MM = tuple(float(w) for w in np.arange(50.0, 121.0, 5.0))
TIERS = ("easy", "moderate", "hard")
GAIT_KEYS = ("contact_time", "flight_time", "land_theta", "land_phi", "land_after_turn",
             "vy_before", "vy_after", "vy_liftoff")

WINDOW = 10
"""Leaps at the end of a run over which the mean climb per leap and the progress are taken."""
CLIMB_FRACTION = 0.25
"""Success needs a climb of at least this fraction of the plain channel's over the same leaps."""
PROGRESS_PER_LEAP = 0.001
"""Success needs the CoM to rise this far (m) per leap of the window above its highest point
before the window: a run that keeps leaping under an obstacle without rising is stalled."""


# ------------------------------------------------------------------------------------------
# Runs (in the worker processes)
# ------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Task:
    """One run: ``study`` in plain/taper/steps/pegs/width; ``value`` the angle (deg), the
    step (mm), the seed or the width (mm); ``tier`` for pegs."""

    study: str
    value: float
    leaps: int
    tier: str = ""

    @property
    def label(self) -> str:
        if self.study == "taper":
            return f"taper {self.value:+.1f} deg"
        if self.study == "steps":
            return f"ledge {self.value:+.0f} mm"
        if self.study == "pegs":
            return f"pegs-{self.tier}-s{int(self.value)}"
        if self.study == "width":
            return f"plain d = {self.value:.0f} mm"
        return "plain"


def environment_of(task: Task):
    """The task's environment (None for the plain channels of other widths)."""
    from dynaclimb.environment import courses, generators

    if task.study == "plain" or (task.study == "steps" and task.value == 0):
        return generators.parallel(D, name="plain")
    if task.study == "taper":
        return generators.taper(D, math.radians(task.value), y0=TAPER_Y0, length=TAPER_LENGTH)
    if task.study == "steps":
        return generators.steps(D, 0.1, task.value / 1000.0, 1, y0=STEP_Y0, side="both")
    if task.study == "pegs":
        return courses.course("pegs", task.tier, int(task.value))
    return None


def params_of(task: Task):
    from dynaclimb.params import preset

    p = preset("paper-sim")
    if task.study == "width":
        return dataclasses.replace(p, channel=dataclasses.replace(p.channel, d=task.value / 1e3))
    return dataclasses.replace(p, environment=environment_of(task))


_PAIR = re.compile(r"([a-z]+-[a-z]+)@(left|right|peg (\d+))(?:\[(seg|vertex) (\d+)\])?:([a-z+\-]+)")


def pairs_of(mode: str) -> list[tuple[str, str, str]]:
    """(body feature, environment feature, state) of each contact in a mode label:
    ``stance[top-edge@peg 6:slip+]`` -> [("top-edge", "peg 6", "slip+")]; a wall feature
    is named ``left seg 1``, ``right vertex 2``."""
    out = []
    for m in _PAIR.finditer(mode):
        body, where, peg, kind, index, state = m.groups()
        feat = where if peg is not None or kind is None else f"{where} {kind} {index}"
        out.append((body, feat, state))
    return out


def _wall_x(wall, y: float) -> float:
    pts = np.asarray(wall, dtype=float)
    return float(np.interp(y, pts[:, 1], pts[:, 0]))


def peg_rows(env) -> list[dict]:
    """Each peg: index, centre, radius, the wall it stands by and how far it reaches into
    the channel from that wall (m)."""
    rows = []
    for i, (x, y, r) in enumerate(env.pegs):
        xl, xr = _wall_x(env.left_wall, y), _wall_x(env.right_wall, y)
        side = "left" if x - xl < xr - x else "right"
        reach = (x + r - xl) if side == "left" else (xr - (x - r))
        rows.append(dict(index=i, x=x, y=y, r=r, side=side, reach=reach))
    return rows


def special(feature: str, env) -> bool:
    """A feature other than a plain stretch of wall: a peg, a wall vertex or a ledge."""
    if feature.startswith("peg") or " vertex " in feature:
        return True
    if " seg " in feature and env is not None:
        side, _, j = feature.split()
        wall = env.left_wall if side == "left" else env.right_wall
        j = int(j)
        return wall[j][1] == wall[j + 1][1]
    return False


def run_task(task: Task) -> dict:
    """Simulate one task and measure it; never raises (a raising run is a row with its
    one-line message)."""
    t0 = time.perf_counter()
    out: dict[str, Any] = dict(study=task.study, value=task.value, tier=task.tier,
                               label=task.label, leaps_asked=task.leaps)
    try:
        out.update(_measure(task))
    except Exception as exc:  # a run that raises is a failure row, not the end of the study
        line = f"{type(exc).__name__}: {exc}".splitlines()[0]
        out.update(status="raised", message=line, leaps=0,
                   trace=traceback.format_exc(limit=3).splitlines()[-1])
    out["wall_time"] = time.perf_counter() - t0
    return out


def _measure(task: Task) -> dict:
    from dynaclimb.analysis.metrics import leap_table, summarize
    from dynaclimb.model import kinematics as km
    from dynaclimb.simulation import simulate

    p = params_of(task)
    env = p.environment
    traj = simulate(p, leaps=task.leaps)
    robot = p.robot
    com = km.com_rows(traj.q, robot)
    t = traj.t
    lt = leap_table(traj)
    n = len(lt)
    w = min(WINDOW, max(1, n // 2)) if n else 0
    a_top = robot.L - robot.hinge_height

    def top_y(q) -> float:
        return float(q[1] + a_top * math.cos(q[2]))

    def width(y: float) -> float:
        return float(env.width_at(y)) if env is not None else p.channel.d

    ev = traj.events
    ev_t = np.array([e.t for e in ev])
    imp = [e for e in ev if e.kind == "impact"]
    imp_t = np.array([e.t for e in imp])
    omega = p.drive.omega
    into_flight = [e for e in ev if e.mode_after == "flight" and e.kind in ("liftoff", "impact",
                                                                              "touchdown")]
    flight_t = np.array([e.t for e in into_flight])
    leap_width, leap_top, gait = [], [], []
    for ts, te in zip(lt["t_start"].to_numpy(), lt["t_end"].to_numpy()):
        e = imp[int(np.argmin(np.abs(imp_t - te)))]
        yt = top_y(e.q_before)
        leap_top.append(yt)
        leap_width.append(width(yt))
        # the leap's last move into flight (its lift-off) and its landing
        k = int(np.searchsorted(flight_t, te, side="left")) - 1
        lift = into_flight[k] if k >= 0 and flight_t[k] >= ts else None
        q1, qd1 = np.asarray(e.q_before, dtype=float), np.asarray(e.qd_before, dtype=float)
        vy_land = float(km.com_velocity(np.asarray(e.q_after, dtype=float),
                                        np.asarray(e.qd_after, dtype=float), robot)[1])
        if lift is None:
            t_lift, vy_lift = math.nan, math.nan
        else:
            t_lift = lift.t
            vy_lift = float(km.com_velocity(np.asarray(lift.q_after, dtype=float),
                                            np.asarray(lift.qd_after, dtype=float), robot)[1])
        turn = ((omega * e.t + p.drive.phase - 0.5 * math.pi) % math.pi) / omega
        gait.append((t_lift - ts, te - t_lift, abs(q1[2]), abs(q1[3]), turn,
                     float(km.com_velocity(q1, qd1, robot)[1]), vy_land, vy_lift))
    t_win = float(lt["t_start"].iloc[-w]) if w else float(t[0])
    before = com[t < t_win, 1]
    progress = float(com[t >= t_win, 1].max() - (before.max() if before.size else com[0, 1]))
    last = slice(-w, None) if w else slice(0, 0)

    # contacts over the window: (body, feature) pairs entering each mode
    window_pairs: Counter = Counter()
    all_pairs: Counter = Counter()
    for e in ev:
        for body, feat, _ in pairs_of(e.mode_after):
            all_pairs[(body, feat)] += 1
            if e.t >= t_win:
                window_pairs[(body, feat)] += 1
    # the window's impacts: the body feature, the features of the mode after, the impulse
    impacts = [(e.t, e.corner, [f for _, f, _ in pairs_of(e.mode_after)],
                float(e.impulse[0]), float(e.impulse[1])) for e in imp]
    window_impacts = [x for x in impacts if x[0] >= t_win]
    ends = [e for e in ev if e.kind == "end"]
    final_mode = ""
    for e in reversed(ev):
        if e.kind != "end":
            final_mode = e.mode_after
            break
    res = dict(
        status=str(traj.status), message=traj.message, leaps=n, window=w,
        climb=float(com[-1, 1] - com[0, 1]), com_max=float(com[:, 1].max() - com[0, 1]),
        com_end=float(com[-1, 1]), top_end=top_y(traj.q[-1]),
        top_max=float(np.max(traj.q[:, 1] + a_top * np.cos(traj.q[:, 2]))),
        hinge_max=float(traj.q[:, 1].max()),
        width_end=width(top_y(traj.q[-1])),
        dy_last=float(lt["dy"].iloc[last].mean()) if w else math.nan,
        flight_rise_last=float(lt["flight_rise"].iloc[last].mean()) if w else math.nan,
        leap_time_last=float(lt["leap_time"].iloc[last].mean()) if w else math.nan,
        progress=progress, t_end=float(t[-1]), t_window=t_win,
        # the window's leaps, means: contact time (opening impact to lift-off) and flight
        # time (s); |theta| and |phi| just before the landing (rad), the time from the
        # pendulum's last turn (phi = +/-A) to the landing (s); the CoM's vertical
        # speed just before and just after the landing, and just after the lift-off (m/s)
        gait_last=dict(zip(GAIT_KEYS, (float(v) for v in np.nanmean(np.asarray(gait[last]), axis=0))))
        if w else dict.fromkeys(GAIT_KEYS, math.nan),
        dy=lt["dy"].to_numpy().tolist(), leap_width=leap_width, leap_top=leap_top,
        window_pairs=[(b, f, c) for (b, f), c in window_pairs.most_common()],
        window_impacts=window_impacts,
        all_pairs=[(b, f, c) for (b, f), c in all_pairs.most_common()],
        final_mode=final_mode, end_label=ends[-1].mode_after if ends else "",
        painleve=int(traj.stats.get("painleve_fallbacks", 0)),
        impact_bodies=sorted({e.corner for e in imp if e.t >= t_win and e.corner}),
        first_impacts=[e.corner for e in imp[:8]],
        engine=str(traj.stats.get("engine", "")),
        last_events=[(e.t, e.kind, e.corner, e.wall, e.mode_after) for e in ev[-8:]],
    )
    if task.study == "width":
        s = summarize(traj)
        res.update(gait=s.gait, dy_leap=s.dy_leap)
    if env is not None:
        res["pegs"] = peg_rows(env)
        for pg in res["pegs"]:  # every impact that closed a contact with the peg
            name = f"peg {pg['index']}"
            pg["impacts"] = [(b, iy < 0) for _t, b, fs, _ix, iy in impacts if name in fs]
        res["special"] = [(b, f, c) for b, f, c in res["window_pairs"] if special(f, env)]
    # the body near the end, for a picture of a failure: the last impacts and the end pose
    picks = [e for e in imp if e.t >= ev_t[-1] - 0.25][-4:]
    res["snapshots"] = [(e.t, list(map(float, e.q_before)), e.kind) for e in picks]
    res["snapshots"].append((float(t[-1]), list(map(float, traj.q[-1])), "end"))
    keep = t >= max(float(t[0]), float(t[-1]) - 0.3)
    step = max(1, int(keep.sum()) // 300)
    res["trail"] = [list(map(float, row)) for row in traj.q[keep][::step, :2]]
    return res


# ------------------------------------------------------------------------------------------
# Outcomes and diagnoses (in the main process)
# ------------------------------------------------------------------------------------------

def thresholds(plain: dict) -> tuple[float, float]:
    """(least climb, least progress over the window) of a success, from the plain run."""
    climb = plain.get("climb", math.nan)
    least = CLIMB_FRACTION * climb if math.isfinite(climb) and climb > 0 else 0.0
    return least, PROGRESS_PER_LEAP


def outcome(r: dict, least_climb: float) -> str:
    """climbed (the success), stalled, slow, or the run's status when it stopped early."""
    if r["status"] != "completed":
        return r["status"]
    if r["progress"] < PROGRESS_PER_LEAP * r["window"]:
        return "stalled"
    if r["climb"] < least_climb:
        return "slow"
    return "climbed"


def _mm(x: float, nd: int = 1) -> str:
    return f"{1e3 * x:.{nd}f}" if x is not None and math.isfinite(x) else "n/a"


def _ms(x: float, nd: int = 1) -> str:
    return f"{1e3 * x:.{nd}f}" if x is not None and math.isfinite(x) else "n/a"


def _m(x: float, nd: int = 3) -> str:
    return f"{x:.{nd}f}" if x is not None and math.isfinite(x) else "n/a"


def describe_feature(feature: str, env_pegs: list[dict] | None, env=None) -> str:
    """A feature named for a reader: ``peg 6 (right wall, y = 0.105 m, r = 5 mm, reaching
    12 mm in)``, ``the ledge's corner (left wall, y = 0.120 m)``."""
    if feature.startswith("peg") and env_pegs is not None:
        pg = env_pegs[int(feature.split()[1])]
        return (f"{feature} ({pg['side']} wall, y = {pg['y']:.3f} m, r = {_mm(pg['r'], 0)} mm, "
                f"reaching {_mm(pg['reach'], 1)} mm in)")
    parts = feature.split()
    if len(parts) == 3 and env is not None:
        side, kind, j = parts[0], parts[1], int(parts[2])
        wall = env.left_wall if side == "left" else env.right_wall
        if kind == "vertex":
            x, y = wall[j]
            return f"the {side} wall's corner at y = {y:.3f} m (x = {_mm(x)} mm)"
        (_, y0), (_, y1) = wall[j], wall[j + 1]
        if y0 == y1:
            return f"the {side} wall's ledge at y = {y0:.3f} m"
        return f"the {side} wall (segment {j}, y = {y0:.2f}-{y1:.2f} m)"
    return feature


BODY_WORDS = {"top-edge": "top edge", "bottom-edge": "bottom edge", "left-edge": "left side",
              "right-edge": "right side"}


def _bodies(names) -> str:
    words = [BODY_WORDS.get(b, f"{b} corner") for b in names]
    return ", ".join(dict.fromkeys(words)) or "n/a"


CAUSES = {
    "under": "stuck under a peg, struck from below",
    "on": "stuck on a peg, landing on it every time and never above it",
    "inconsistent": "inconsistent contact, the top edge sliding under a peg",
    "inconsistent contact": "inconsistent contact",
    "narrow": "too narrow, a regular gait that barely climbs",
    "slow": "slow",
    "fell": "fell", "jammed": "jammed", "chattering": "chattering", "raised": "raised",
}
"""The causes a failure is put down to (``diagnosis["cause"]`` is the key)."""


def _word(feature: str | None) -> str:
    if not feature:
        return "n/a"
    if feature.startswith("peg"):
        return feature
    return "the ledge" if " vertex " in feature or " seg " in feature else feature


def diagnose(r: dict, env=None) -> dict:
    """Where (height and feature, the body's feature touching it) and why a run failed,
    read from its final mode, its contacts and impacts over the last leaps and its status."""
    oc = r["outcome"]
    pegs = r.get("pegs")
    if oc == "raised":
        return dict(cause="raised", label="raised", feature="n/a", culprit=None, bodies="n/a",
                    height=math.nan, why=r["message"])
    w = r.get("window", 0)
    rise = r.get("progress", math.nan)
    rose = (f"its CoM's highest point in them was {_mm(abs(rise))} mm "
            f"{'above' if rise >= 0 else 'below'} its best before them")

    def group(f: str) -> str:  # a ledge's corners and faces, on both walls, are one feature
        return f if f.startswith("peg") else "the ledge"

    # the window's impacts at pegs and ledges, with the sign of the impulse's vertical part
    hits: list[tuple[str, str, bool]] = []  # (feature, body, pushed down)
    for _t, body, fs, _ix, iy in r.get("window_impacts", []):
        for f in fs:
            if special(f, env):
                hits.append((group(f), body, iy < 0))
                break
    pair_counts: Counter = Counter()
    for _b, f, c in r.get("special", []):
        pair_counts[f] += c

    def tally(items) -> str:
        c = Counter(items)
        return ", ".join(f"the {BODY_WORDS.get(b, b + ' corner')} on {f} {n}x"
                         for (f, b), n in c.most_common())

    culprit, bodies, extra = None, [], []
    final = pairs_of(r.get("final_mode", ""))
    if oc not in ("stalled", "slow", "climbed") and final:
        pick = [(b, f) for b, f, _ in final if special(f, env)] or [(b, f) for b, f, _ in final]
        culprit = pick[0][1]
        bodies = [b for b, f in pick if f == culprit]
    elif hits:
        per = Counter(f for f, _b, _d in hits)
        grouped = Counter()
        for f, c in pair_counts.items():
            grouped[group(f)] += c
        order = sorted(per, key=lambda f: (-per[f], -grouped[f]))
        top = order[0]
        extra = order[1:]
        culprit = top if top != "the ledge" else max(
            (f for f in pair_counts if group(f) == top), key=lambda f: pair_counts[f])
        bodies = list(dict.fromkeys(b for _f, b, _d in hits))
    elif pair_counts:
        culprit = pair_counts.most_common(1)[0][0]
        bodies = [b for b, f, _ in r.get("window_pairs", []) if f == culprit]
    height = math.nan
    if culprit and culprit.startswith("peg") and pegs:
        height = pegs[int(culprit.split()[1])]["y"]
    elif culprit and env is not None and len(culprit.split()) == 3:
        side, _, j = culprit.split()
        wall = env.left_wall if side == "left" else env.right_wall
        height = float(wall[int(j)][1])
    feat = describe_feature(culprit, pegs, env) if culprit else "n/a"
    if culprit and group(culprit) == "the ledge" and oc == "stalled" and hits:
        parts = sorted((f for f in pair_counts if group(f) == "the ledge"),
                       key=lambda f: -pair_counts[f])
        feat = _and([describe_feature(f, pegs, env) for f in parts])
    if extra:
        feat += " and " + ", ".join(describe_feature(f, pegs, env) for f in extra)
    word = _word(culprit)
    if oc == "inconsistent":
        cause = "inconsistent" if "top-edge" in bodies else "inconsistent contact"
        why = (f"the {_bodies(bodies)} slides along the underside of {word} as the body turns, "
               "and no contact state is consistent (Painleve-type); "
               f"{r['painleve']} earlier contact problem(s) of the run had needed the "
               "large-mu slide")
    elif oc == "stalled" and hits:
        down = [(f, b) for f, b, d in hits if d]
        up = [(f, b) for f, b, d in hits if not d]
        cause = "under" if down else "on"
        parts = []
        if down:
            parts.append(f"struck from below (the impulse pushing the body down): {tally(down)}")
        if up:
            parts.append(f"landed on (the impulse pushing up, as a wall's does): {tally(up)}")
        why = f"over the last {w} leaps, " + "; ".join(parts) + f"; {rose}"
    elif oc == "stalled":
        cause = "narrow"
        where = sorted({f for _b, f, _c in r.get("window_pairs", [])})
        bodies = sorted({b for b, _f, _c in r.get("window_pairs", [])})
        feat = " and ".join(describe_feature(f, pegs, env) for f in where)
        why = (f"a regular gait: every landing of the last {w} leaps is a top corner on a "
               f"wall; {_mm(r['width_end'], 0)} mm wide, it gains {_mm(r['dy_last'], 2)} mm per "
               f"leap, and {rose}")
    elif oc == "slow":
        cause = "slow"
        why = f"still climbing at the end, but only {_m(r['climb'])} m in {r['leaps']} leaps"
    elif oc in ("fell", "jammed", "chattering"):
        cause = oc
        why = f"{r['message']}; last contact: the {_bodies(bodies)} on {word}"
    else:
        cause = oc
        why = r.get("message", "")
    label = {"under": f"stuck under {word}", "on": f"stuck on {word}",
             "inconsistent": f"inconsistent contact under {word}",
             "narrow": "too narrow to climb"}.get(cause, cause)
    return dict(cause=cause, label=label, feature=feat, culprit=culprit, bodies=_bodies(bodies),
                height=height, why=why)


# ------------------------------------------------------------------------------------------
# Figures
# ------------------------------------------------------------------------------------------

MARKERS = {"climbed": ("o", "black", "climbed (success)"),
           "slow": ("D", "0.45", "still climbing, slowly"),
           "stalled": ("s", "tab:red", "stalled (leaps, no progress)"),
           "inconsistent": ("X", "tab:orange", "inconsistent contact"),
           "fell": ("v", "tab:blue", "fell"),
           "jammed": ("P", "tab:purple", "jammed"),
           "chattering": ("*", "tab:green", "chattering"),
           "raised": ("x", "0.3", "raised")}


def _marker(oc: str) -> tuple[str, str, str]:
    return MARKERS.get(oc, ("^", "0.5", oc))


def figure_sweep(rows: list[dict], xlabel: str, title: str, plain: dict):
    """Climb and mean dy of the last leaps against the swept value, markers by outcome."""
    from matplotlib.figure import Figure

    from dynaclimb.plot.style import STYLE
    import matplotlib

    with matplotlib.rc_context(STYLE):
        fig = Figure(figsize=(8.0, 3.4), layout="constrained")
        ax1, ax2 = fig.subplots(1, 2)
        xs = [r["value"] for r in rows]
        for ax, key, scale, ylabel in ((ax1, "climb", 1.0, "climb over the run (m)"),
                                       (ax2, "dy_last", 1e3, "mean dy per leap, last leaps (mm)")):
            ys = [scale * r.get(key, math.nan) for r in rows]
            ax.plot(xs, ys, color="0.6", lw=0.8, zorder=1)
            seen = set()
            for x, y, r in zip(xs, ys, rows):
                m, c, lab = _marker(r["outcome"])
                ax.plot([x], [y if math.isfinite(y) else 0.0], marker=m, color=c,
                        linestyle="none", markersize=6, zorder=3,
                        label=None if r["outcome"] in seen else lab)
                seen.add(r["outcome"])
            if math.isfinite(plain.get(key, math.nan)):
                ax.axhline(scale * plain[key], color="0.5", lw=0.8, ls="--",
                           label="plain channel, d = 80 mm")
            ax.axhline(0.0, color="black", lw=0.5)
            ax.set_xlabel(xlabel)
            ax.set_ylabel(ylabel)
            ax.grid(True)
        ax1.legend(loc="best")
        fig.suptitle(title)
    return fig


def figure_width(taper: list[dict], steps: list[dict], widths: list[dict],
                 reach: float | None = None):
    """dy per leap against the channel width at the body's top, for every taper leap, the
    last leaps after each ledge, and the plain channels from rest."""
    from matplotlib.figure import Figure

    from dynaclimb.plot.style import STYLE
    import matplotlib

    with matplotlib.rc_context(STYLE):
        fig = Figure(figsize=(6.4, 4.0), layout="constrained")
        ax = fig.subplots()
        first = True
        for r in taper:
            if r["status"] == "raised" or not r.get("dy"):
                continue
            w = np.asarray(r["leap_width"][WINDOW:]) * 1e3
            dy = np.asarray(r["dy"][WINDOW:]) * 1e3
            ax.plot(w, dy, ".", color="0.55", markersize=2.5,
                    label=f"taper runs, every leap after the {WINDOW}th" if first else None)
            first = False
        first = True
        for r in steps:
            if r["outcome"] != "climbed" or not r.get("dy") or r["value"] == 0:
                continue
            k = r["window"]
            w = np.asarray(r["leap_width"][-k:]) * 1e3
            dy = np.asarray(r["dy"][-k:]) * 1e3
            ax.plot(w, dy, "s", mfc="none", color="tab:blue", markersize=3.5,
                    label="ledge runs that succeed, last leaps" if first else None)
            first = False
        ok = [r for r in widths if r["status"] == "completed" and math.isfinite(r.get("dy_leap", math.nan))]
        bad = [r for r in widths if r not in ok]
        if ok:
            ax.plot([r["value"] for r in ok], [1e3 * r["dy_leap"] for r in ok], "o-", color="black",
                    markersize=5, label="plain channel of that width, from rest: steady dy_leap")
        if bad:
            ax.plot([r["value"] for r in bad], [0.0] * len(bad), "v", color="tab:red", markersize=7,
                    linestyle="none", label="plain channel from rest: fell / failed (drawn at 0)")
        if reach is not None:
            ax.axvline(1e3 * reach, color="tab:red", lw=0.8, ls=":",
                       label="from rest, no wall within the body's reach beyond this width")
        ax.axhline(0.0, color="black", lw=0.5)
        ax.set_xlabel("channel width at the body's top, at the leap's landing (mm)")
        ax.set_ylabel("CoM height gain per leap (mm)")
        ax.grid(True)
        ax.legend(loc="upper left", fontsize=6.8)
    return fig


def figure_pegs(pegs: list[dict], fates: list[dict]):
    """Outcomes per tier (left) and every peg met, by its reach into the channel (right)."""
    from matplotlib.figure import Figure

    from dynaclimb.plot.style import STYLE
    import matplotlib

    with matplotlib.rc_context(STYLE):
        fig = Figure(figsize=(8.6, 3.6), layout="constrained")
        ax1, ax2 = fig.subplots(1, 2, width_ratios=(1.0, 1.4))
        tiers = [t for t in TIERS if any(r["tier"] == t for r in pegs)]
        kinds = [k for k in MARKERS if any(r["outcome"] == k for r in pegs)]
        bottom = np.zeros(len(tiers))
        for k in kinds:
            n = np.array([sum(r["tier"] == t and r["outcome"] == k for r in pegs) for t in tiers])
            ax1.bar(tiers, n, bottom=bottom, color=_marker(k)[1], edgecolor="black", lw=0.5,
                    label=_marker(k)[2])
            bottom += n
        ax1.set_ylabel("runs")
        ax1.set_xlabel("course tier")
        ax1.set_ylim(0, 1.45 * max(1.0, float(bottom.max())))
        ax1.legend(loc="upper center", fontsize=6.5, ncol=2)
        ax1.set_title("outcome of each course")
        style = {"passed": ("o", "black", "passed (body's hinge rose above it)"),
                 "stopped": ("X", "tab:red", "stopped the climb (the failure's feature)"),
                 "met": ("^", "0.55", "met, not passed (run ended otherwise)")}
        rng = np.random.default_rng(0)
        for fate, (m, c, lab) in style.items():
            pts = [(f["reach"] * 1e3, TIERS.index(f["tier"]) + rng.uniform(-0.18, 0.18))
                   for f in fates if f["fate"] == fate]
            if pts:
                x, y = zip(*pts)
                ax2.plot(x, y, m, color=c, linestyle="none", markersize=5 if fate != "passed" else 3.5,
                         alpha=0.85, label=lab)
        ax2.set_yticks(range(len(TIERS)), TIERS)
        ax2.set_xlabel("peg's reach into the channel from its wall (mm)")
        ax2.set_ylabel("course tier")
        ax2.grid(True, axis="x")
        ax2.set_ylim(-0.5, len(TIERS) - 0.5 + 0.9)
        ax2.legend(loc="upper left", fontsize=6.5, ncol=2)
        ax2.set_title("every peg the body's top reached")
    return fig


def figure_failures(cases: list[tuple[dict, dict]]):
    """The body at its last impacts before each shown failure, with the walls and pegs."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Circle, Polygon

    from dynaclimb.plot.robot import body_outline, bob_position
    from dynaclimb.plot.scenery import draw_scenery
    from dynaclimb.plot.style import STYLE
    import matplotlib

    with matplotlib.rc_context(STYLE):
        fig = Figure(figsize=(3.6 * len(cases) + 0.4, 4.8), layout="constrained")
        axes = np.atleast_1d(fig.subplots(1, len(cases)))
        for ax, (r, dg) in zip(axes, cases):
            p = params_of(Task(r["study"], r["value"], r["leaps_asked"], r["tier"]))
            snaps = r["snapshots"]
            ys = [s[1][1] for s in snaps]
            y_lo, y_hi = min(ys) - 0.03, max(ys) + 0.1
            draw_scenery(ax, p, y_lo, y_hi, width=0.012)
            culprit = dg.get("culprit") or ""
            if culprit.startswith("peg"):
                x, y, rr = p.environment.pegs[int(culprit.split()[1])]
                ax.add_patch(Circle((x, y), rr, facecolor="tab:red", edgecolor="black", lw=0.8,
                                    zorder=4))
            trail = np.asarray(r["trail"])
            ax.plot(trail[:, 0], trail[:, 1], color="0.6", lw=0.7, zorder=2, label="hinge, last 0.3 s")
            shades = np.linspace(0.75, 0.0, len(snaps))
            for k, ((t, q, kind), g) in enumerate(zip(snaps, shades)):
                out = body_outline(np.asarray(q), p.robot)
                ax.add_patch(Polygon(out[:-1], closed=True, facecolor="none",
                                     edgecolor=str(g), lw=1.5 if kind == "end" else 0.9, zorder=5,
                                     label=("body at the last landings (light to dark)"
                                            if k == 0 else "body at the end" if kind == "end"
                                            else None)))
                bob = bob_position(np.asarray(q), p.robot)
                ax.plot([q[0], bob[0]], [q[1], bob[1]], color=str(g), lw=0.7, zorder=5)
                if k == 0 or kind == "end":
                    top = out[:-1][np.argmax(out[:-1, 1])]
                    ax.text(top[0], top[1] + 0.003, f"t = {t:.3f} s", fontsize=6.5,
                            color=str(g), ha="center", zorder=6)
            ax.set_aspect("equal")
            ax.set_ylim(y_lo, y_hi)
            ax.set_xlim(-0.06, 0.06)
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
            ax.set_title(f"{r['label']}: {dg.get('label', r['outcome'])}", fontsize=8.5)
            ax.legend(loc="lower left", fontsize=6)
    return fig


# ------------------------------------------------------------------------------------------
# The study
# ------------------------------------------------------------------------------------------

@dataclass
class StudyResult:
    """Every run's record (``rows``: study name -> list of run dicts), the page and figures."""

    rows: dict[str, list[dict]]
    page: Path
    figures: list[Path] = field(default_factory=list)
    wall_time: float = 0.0


def tasks_for(leaps: int, seeds: int, angles, steps, widths, tiers) -> list[Task]:
    out = [Task("plain", 0.0, leaps)]
    out += [Task("taper", float(a), leaps) for a in angles]
    out += [Task("steps", float(s), leaps) for s in steps if s != 0]
    out += [Task("pegs", float(s), leaps, t) for t in tiers for s in range(seeds)]
    out += [Task("width", float(w), leaps) for w in widths]
    return out


def _progress(r: dict) -> None:
    print(f"  [{r['wall_time']:5.1f} s] {r['label']:22s} {r['status']:12s} "
          f"climb={_m(r.get('climb', math.nan))} m", file=sys.stderr, flush=True)


def run_all(tasks: list[Task], workers: int) -> list[dict]:
    """Every task's record, in the tasks' order; a worker that dies is a failure row."""
    if workers <= 1:
        out = []
        for task in tasks:
            out.append(run_task(task))
            _progress(out[-1])
        return out
    results: list[dict | None] = [None] * len(tasks)
    with ProcessPoolExecutor(max_workers=workers) as ex:
        futs = {ex.submit(run_task, task): i for i, task in enumerate(tasks)}
        for fut in futs:  # submitted order; every future is waited for
            i = futs[fut]
            try:
                results[i] = fut.result()
            except Exception as exc:  # the worker process itself died
                t = tasks[i]
                results[i] = dict(study=t.study, value=t.value, tier=t.tier, label=t.label,
                                  leaps_asked=t.leaps, status="raised", leaps=0, wall_time=0.0,
                                  message=f"{type(exc).__name__}: {exc}".splitlines()[0])
            _progress(results[i])
    return results  # type: ignore[return-value]


def run_study(out: Path | str = ROOT / "docs", *, leaps: int = 40, seeds: int = 10, workers: int = 2,
              angles=ANGLES_DEG, steps=STEPS_MM, widths=WIDTHS_MM, tiers=TIERS,
              command: str | None = None, records: Path | str | None = None) -> StudyResult:
    """Run the study and write ``out/environment-study.md`` and ``out/img/env-study-*.png``
    (and every run's record to the JSON file ``records``, when given)."""
    t0 = time.perf_counter()
    recs = run_all(tasks_for(leaps, seeds, angles, steps, widths, tiers), workers)
    wall = time.perf_counter() - t0
    if records is not None:
        Path(records).parent.mkdir(parents=True, exist_ok=True)
        Path(records).write_text(json.dumps(
            dict(leaps=leaps, seeds=seeds, workers=workers, wall=wall, records=recs),
            default=lambda o: o.item() if hasattr(o, "item") else str(o)))
    return write_study(recs, out, leaps=leaps, seeds=seeds, workers=workers,
                       wall=wall, command=command or COMMAND,
                       zero_step=0 in [float(v) for v in steps])


def write_study(records: list[dict], out: Path | str, *, leaps: int, seeds: int, workers: int,
                wall: float, command: str, zero_step: bool = True) -> StudyResult:
    """Judge the runs' records, draw the figures and write the page."""
    out = Path(out)
    rows: dict[str, list[dict]] = {k: [] for k in ("plain", "taper", "steps", "pegs", "width")}
    for r in records:
        rows[r["study"]].append(r)
    plain = rows["plain"][0]
    least, _ = thresholds(plain)
    for r in records:
        r["outcome"] = "raised" if r["status"] == "raised" else outcome(r, least)
    if zero_step:  # the 0 mm ledge is the plain channel
        rows["steps"].append(dict(plain, study="steps", value=0.0, label="ledge +0 mm"))
        rows["steps"].sort(key=lambda r: r["value"])
    for key in ("taper", "steps", "pegs"):
        for r in rows[key]:
            env = None
            if r["status"] != "raised":
                env = environment_of(Task(r["study"], r["value"], leaps, r["tier"]))
            r["diagnosis"] = diagnose(r, env) if r["outcome"] != "climbed" else None
    fates = peg_fates(rows["pegs"])
    img = out / "img"
    from dynaclimb.plot.style import save_figure

    figs = []

    def save(fig, name):
        figs.append(save_figure(fig, img / name, dpi=110))

    if rows["taper"]:
        save(figure_sweep(rows["taper"], "half-angle of each wall (deg; < 0 narrows)",
                          f"Taper: the walls lean from y = {TAPER_Y0:g} m", plain),
             "env-study-taper.png")
    if rows["steps"]:
        save(figure_sweep(rows["steps"], "ledge step of each wall (mm; > 0 inward)",
                          f"Ledge on both walls at y = {STEP_Y0:g} m", plain), "env-study-steps.png")
    if rows["taper"] or rows["steps"] or rows["width"]:
        from dynaclimb.params import preset

        save(figure_width(rows["taper"], rows["steps"], rows["width"],
                          free_reach(preset("paper-sim"))), "env-study-width.png")
    if rows["pegs"]:
        save(figure_pegs(rows["pegs"], fates), "env-study-pegs.png")
    shown = failures_to_show(rows["pegs"])
    if shown:
        save(figure_failures(shown), "env-study-failures.png")
    page = out / PAGE
    page.parent.mkdir(parents=True, exist_ok=True)
    text = write_page(rows, plain, fates, shown, leaps=leaps, seeds=seeds, workers=workers,
                      wall=wall, command=command, least=least)
    page.write_text(text)
    return StudyResult(rows=rows, page=page, figures=figs, wall_time=wall)


def peg_fates(pegs: list[dict]) -> list[dict]:
    """Every peg a peg run's body reached (its top rose to the peg's bottom, or it touched
    the peg): passed (the hinge rose above the peg's top), stopped (the failure's feature)
    or met; ``touched``: the body's features that touched it."""
    out = []
    for r in pegs:
        if r["status"] == "raised":
            continue
        dg = r.get("diagnosis") or {}
        stop = dg.get("culprit") if r["outcome"] != "climbed" else None
        for pg in r["pegs"]:
            name = f"peg {pg['index']}"
            touched = sorted({b for b, f, _ in r["all_pairs"] if f == name})
            if r["top_max"] < pg["y"] - pg["r"] and not touched:
                continue
            fate = ("stopped" if name == stop else
                    "passed" if r["hinge_max"] > pg["y"] + pg["r"] else "met")
            out.append(dict(tier=r["tier"], seed=int(r["value"]), fate=fate, reach=pg["reach"],
                            r=pg["r"], y=pg["y"], touched=touched,
                            struck=sum(1 for _b, down in pg.get("impacts", []) if down),
                            landed=sum(1 for _b, down in pg.get("impacts", []) if not down)))
    return out


def failures_to_show(pegs: list[dict]) -> list[tuple[dict, dict]]:
    """Two failures to draw: the first (by tier and seed) of the commonest cause, and of an
    inconsistent end if there is one, else of the next commonest cause."""
    fails = [r for r in pegs if r["outcome"] not in ("climbed", "raised") and r.get("snapshots")]
    by_cause: dict[str, list[dict]] = {}
    for r in fails:
        by_cause.setdefault(r["diagnosis"]["cause"], []).append(r)
    causes = sorted(by_cause, key=lambda c: -len(by_cause[c]))
    if "inconsistent" in causes[1:]:
        causes = [causes[0], "inconsistent"]
    return [(by_cause[c][0], by_cause[c][0]["diagnosis"]) for c in causes[:2]]


# ------------------------------------------------------------------------------------------
# The page
# ------------------------------------------------------------------------------------------

def table(header: list[str], rows: list[list[str]], align: str | None = None) -> str:
    align = align or ("l" + "r" * (len(header) - 1))
    sep = ["---:" if a == "r" else ":---" for a in align]
    lines = ["| " + " | ".join(header) + " |", "| " + " | ".join(sep) + " |"]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines)


def _ok(r: dict) -> str:
    return "yes" if r["outcome"] == "climbed" else "no"


def sweep_table(rows: list[dict], head: str, fmt) -> str:
    body = []
    for r in rows:
        dg = r.get("diagnosis")
        if r["status"] == "raised":
            body.append([fmt(r["value"]), "raised", "0", "n/a", "n/a", "n/a", "n/a", "raised", "no",
                         r["message"]])
            continue
        note = "" if dg is None else f"{dg['label']}: {dg['feature']}"
        body.append([fmt(r["value"]), r["status"], str(r["leaps"]), _m(r["climb"]),
                     _mm(r["dy_last"], 2), _mm(r["flight_rise_last"], 2), _mm(r["width_end"], 1),
                     r["outcome"], _ok(r), note])
    return table([head, "status", "leaps", "climb (m)", "mean dy, last leaps (mm)",
                  "of it in flight (mm)", "width at the end (mm)", "outcome", "success",
                  "failure: where"], body, "lllrrrrlll")


def plain_curve(widths: list[dict]) -> tuple[np.ndarray, np.ndarray]:
    """(widths in mm, steady dy_leap in mm) of the plain channels from rest that climb in the
    paper-sim gait (landing on the top corners only)."""
    ok = [r for r in widths if r["status"] == "completed" and r.get("gait", "").endswith("climbing")
          and r.get("impact_bodies") and all(b.startswith("top") for b in r["impact_bodies"])]
    ok.sort(key=lambda r: r["value"])
    return (np.array([r["value"] for r in ok]), np.array([1e3 * r["dy_leap"] for r in ok]))


def width_agreement(taper, steps, widths) -> dict:
    """How far the climb per leap of the taper and ledge runs is from the plain channel's at
    the same width (mm per leap), where the plain channel climbs in the same gait."""
    W, DY = plain_curve(widths)
    out = dict(lo=math.nan, hi=math.nan, ledge=math.nan, ledge_n=0, taper=math.nan,
               taper_narrow=math.nan, taper_mean_wide=math.nan)
    if len(W) < 2:
        return out
    out.update(lo=W[0], hi=W[-1])
    led = [abs(1e3 * r["dy_last"] - np.interp(1e3 * r["width_end"], W, DY)) for r in steps
           if r["outcome"] == "climbed" and W[0] <= 1e3 * r["width_end"] <= W[-1]]
    if led:
        out.update(ledge=max(led), ledge_n=len(led))
    diffs, narrow, wide = [], [], []
    for r in taper:
        if r["status"] == "raised":
            continue
        w = 1e3 * np.asarray(r["leap_width"][WINDOW:])
        dy = 1e3 * np.asarray(r["dy"][WINDOW:])
        m = (w >= W[0]) & (w <= W[-1])
        d = dy[m] - np.interp(w[m], W, DY)
        if d.size:
            diffs.append(np.abs(d).max())
            (narrow if r["value"] <= 0 else wide).append(d)
    if diffs:
        out["taper"] = max(diffs)
    if narrow:
        out["taper_narrow"] = max(np.abs(d).max() for d in narrow)
    if wide:
        out["taper_mean_wide"] = float(np.mean(np.concatenate(wide)))
    return out


def preset_omega() -> float:
    from dynaclimb.params import preset

    return preset("paper-sim").drive.omega


def free_reach(params) -> float:
    """The channel width (m) beyond which paper-sim, released from rest, never touches a wall:
    its body is massless, so in flight the hinge-bob dumbbell keeps zero angular momentum and
    its direction (the pendulum upright, theta = -phi, the hinge on x = 0), and the top corner
    reaches at most L sin A + (W/2) cos A from the middle."""
    r, A = params.robot, params.drive.A
    a_top = r.L - r.hinge_height
    return 2.0 * (a_top * math.sin(A) + 0.5 * r.W * math.cos(A))


def gait_table(runs: list[tuple[str, dict]]) -> str:
    body = []
    for name, r in runs:
        if r["status"] == "raised":
            continue
        g = r["gait_last"]
        body.append([name, _mm(r["width_end"], 0), f"{1e3 * r['leap_time_last']:.1f}",
                     f"{1e3 * g['contact_time']:.1f}", f"{1e3 * g['flight_time']:.1f}",
                     f"{g['land_theta']:.2f}", f"{g['land_phi']:.2f}",
                     _ms(g.get("land_after_turn", math.nan)), f"{g['vy_before']:+.2f}",
                     f"{g['vy_after']:+.2f}", f"{g['vy_liftoff']:+.2f}",
                     _mm(r["flight_rise_last"], 1), _mm(r["dy_last"], 1)])
    return table(["run", "width (mm)", "leap (ms)", "contact (ms)", "flight (ms)",
                  "abs(theta) at landing (rad)", "abs(phi) at landing (rad)",
                  "landing after the pendulum's turn (ms)",
                  "CoM vy before landing (m/s)", "after landing (m/s)", "after lift-off (m/s)",
                  "flight rise (mm)", "dy (mm)"], body)


def _engines(runs) -> str:
    """The engines that ran ``runs``, as the runs' records name them."""
    names = sorted({str(r.get("engine", "")) or "?" for r in runs})
    return " and ".join(f"the {n} engine" for n in names)


def write_page(rows, plain, fates, shown, *, leaps, seeds, workers, wall, command, least) -> str:
    from dynaclimb.params import preset

    taper, steps, pegs, widths = rows["taper"], rows["steps"], rows["pegs"], rows["width"]
    p = preset("paper-sim")
    w = plain.get("window", WINDOW)
    agree = width_agreement(taper, steps, widths)
    reach = free_reach(p)
    n_runs = len(rows["plain"]) + len(taper) + len([s for s in steps if s["value"] != 0]) \
        + len(pegs) + len(widths)
    L: list[str] = []
    add = L.append
    add("# The open-loop gait in tapered channels, at ledges and among pegs")
    add("")
    add("*Generated by `examples/environment_study.py`; every number below is that script's "
        "output. Regenerate with*")
    add("")
    add("```")
    add(command)
    add("```")
    add("")
    add(f"*({n_runs} runs of {leaps} leaps each, {wall / 60:.1f} min with {workers} worker "
        "processes; `make study-env` runs the same). The robot is paper-sim's and so is its "
        f"drive, unchanged: phi = A sin(omega t) (A = {p.drive.A:g} rad, omega = "
        f"{p.drive.omega:g} rad/s) with no feedback, released from rest with the hinge at the "
        "origin (the default start). Only the walls change. The runs in an environment ran on "
        f"{_engines(taper + steps + pegs)} (`docs/environment-contact.md`); the plain channels "
        f"of section 3, without an environment, on {_engines(widths)}.*")
    add("")
    add(summary(rows, plain, fates, leaps, agree, reach))
    add("")
    add("## How a run is judged")
    add("")
    add(f"- **climb**: the CoM's height gain from the run's first sample to its last (m). The "
        f"plain channel (d = 80 mm) climbs {_m(plain.get('climb'))} m in {leaps} leaps.")
    add(f"- **mean dy, last leaps**: the mean CoM height gain per leap, impact to impact "
        f"(`analysis.metrics.leap_table`), over the last {w} leaps; **of it in flight**: the "
        "mean rise from the leap's lift-off to its landing (the rest is gained between the "
        "landing and the next lift-off).")
    add("- **width at the end**: the channel's horizontal free width at the height of the "
        "middle of the body's top edge, at the run's last sample.")
    add(f"- **success**: the run completed its {leaps} leaps, climbed at least "
        f"{CLIMB_FRACTION:g} times the plain channel's climb ({_m(least)} m), and was still climbing "
        f"at the end: over the last {w} leaps its CoM rose at least {_mm(PROGRESS_PER_LEAP, 0)} mm "
        f"per leap ({_mm(PROGRESS_PER_LEAP * w, 0)} mm) above the highest point it had "
        "reached before them.")
    add("- **outcome**: `climbed` (the success); `stalled` (completed its leaps but stopped "
        "rising: it leaps on the spot); `slow` (still rising at the end, but less than the "
        "least climb); otherwise the run's status: `inconsistent` (no contact state is "
        "consistent, a Painleve-type case), `fell`, `jammed`, `chattering`, or `raised` (the "
        "run raised an error; its message is the row's).")
    add("- **where and why** (failures): the feature is the one in the run's last contact mode "
        "when it stopped early, or, for a stall, the peg or ledge the body touched most often "
        f"over the last {w} leaps; the body's feature is the corner or edge touching it, as the "
        "contact modes name them (`stance[top-edge@peg 6:slip+]`: the top edge on peg 6, "
        "sliding up it). A landing there whose impulse pushes the body down means the feature "
        "was struck from below; one that pushes up, as a wall's does, that the body landed on it.")
    add("")

    # --- taper ------------------------------------------------------------------------------
    add("## 1. Taper")
    add("")
    add(f"`generators.taper(0.08, angle, y0={TAPER_Y0:g}, length={TAPER_LENGTH:g})`: the plain "
        f"channel up to y = {TAPER_Y0:g} m, then each wall leans by the half-angle (negative: "
        f"the channel narrows) for {TAPER_LENGTH:g} m of height, and rises straight above. At "
        f"+3 deg the channel is {_mm(D + 2 * TAPER_LENGTH * math.tan(math.radians(3)), 0)} mm "
        f"wide above the taper, at -3 deg {_mm(D - 2 * TAPER_LENGTH * math.tan(math.radians(3)), 0)} "
        "mm. The body's top starts at y = 0.065 m, already in the taper.")
    add("")
    add(sweep_table(taper, "half-angle (deg)", lambda v: f"{v:+.1f}"))
    add("")
    add("![Taper: climb and mean dy against the half-angle](img/env-study-taper.png)")
    add("")
    add(taper_text(taper, plain, agree))
    add("")

    # --- steps ------------------------------------------------------------------------------
    add("## 2. Ledges")
    add("")
    add(f"`generators.steps(0.08, 0.1, step, 1, y0={STEP_Y0:g}, side=\"both\")`: the plain "
        f"channel up to y = {STEP_Y0:g} m, where both walls step by `step` along a horizontal "
        "ledge. Positive steps are inward: the wall above overhangs the channel, which narrows "
        "by twice the step. Negative steps are outward: a shelf facing up, and a wider channel "
        "above. The body's top reaches the ledge after about 10 leaps, in the steady gait. "
        "The 0 mm row is the plain channel.")
    add("")
    add(sweep_table(steps, "step (mm)", lambda v: f"{v:+.0f}"))
    add("")
    add("![Ledges: climb and mean dy against the step](img/env-study-steps.png)")
    add("")
    add(steps_text(steps, agree))
    add("")

    # --- width ------------------------------------------------------------------------------
    add("## 3. What the width alone does")
    add("")
    add("Both sweeps change the channel's width as well as its shape. The figure puts the "
        f"leaps of the taper runs (after the first {WINDOW}) and the last leaps after each "
        "successful ledge against the channel width at the body's top when it lands, beside "
        "the plain channel of each width started from rest (the steady `dy_leap` of "
        "`analysis.metrics.summarize`).")
    add("")
    add("![dy per leap against the channel width](img/env-study-width.png)")
    add("")
    add(width_table(widths))
    add("")
    add(width_text(taper, steps, widths, agree, reach, p))
    add("")

    # --- pegs -------------------------------------------------------------------------------
    add("## 4. Random pegs")
    add("")
    add(f"`courses.course(\"pegs\", tier, seed)` for seeds 0-{seeds - 1} of each tier: the plain "
        "channel with pegs near both walls from y = 0.05 m up (easy: 2 mm pegs, 5 per metre, "
        "reaching at most 6 mm into the channel; moderate: 3 mm, 10 per metre, 12 mm; hard: "
        "5 mm, 20 per metre, 18 mm; `docs/environments.md`). The middle of the channel, at "
        "least 44 mm wide, stays open for the body (W = 40 mm). A peg is *reached* when the "
        "body's top rises to its bottom, and *passed* when the hinge rises above its top.")
    add("")
    add(pegs_tier_table(pegs, fates))
    add("")
    add("![Outcomes per tier, and the pegs reached by their reach](img/env-study-pegs.png)")
    add("")
    add("### The failures")
    add("")
    add(failure_table(pegs))
    add("")
    if shown:
        names = " and ".join(f"{r['label']} ({r['diagnosis']['label']})" for r, _ in shown)
        add("![The body at its last landings before two failures](img/env-study-failures.png)")
        add("")
        add(f"*{names}: the body's outline at its last landings (light to dark) and at the "
            "run's end (thick), the pendulum as a thin line, the hinge's path over the last "
            "0.3 s in grey; the failure's peg in red.*")
        add("")
    add(pegs_text(pegs, fates))
    add("")
    return "\n".join(L).rstrip() + "\n"


# --- prose, each statement backed by the runs -------------------------------------------------

def _ends(rows: list[dict]) -> tuple[dict, dict]:
    ok = [r for r in rows if r["status"] != "raised"] or rows
    return min(ok, key=lambda r: r["value"]), max(ok, key=lambda r: r["value"])


def summary(rows, plain, fates, leaps, agree, reach) -> str:
    taper, steps, pegs, widths = rows["taper"], rows["steps"], rows["pegs"], rows["width"]
    out = ["## Summary", ""]
    if taper:
        ok = [r for r in taper if r["outcome"] == "climbed"]
        early = [r for r in taper if r["status"] != "completed"]
        lo, hi = _ends(taper)
        head = (f"all {len(taper)} half-angles from {lo['value']:+.1f} to {hi['value']:+.1f} "
                "deg succeed" if len(ok) == len(taper) else
                f"{len(ok)} of {len(taper)} half-angles from {lo['value']:+.1f} to "
                f"{hi['value']:+.1f} deg succeed")
        head += "; none stops early" if not early else f"; {len(early)} stop early"
        out.append(
            f"- **Taper**: {head}. The climb over {leaps} "
            f"leaps grows with the angle, from {_m(lo.get('climb'))} m to {_m(hi.get('climb'))} m "
            f"(plain: {_m(plain.get('climb'))} m); the last leaps gain "
            f"{_mm(lo.get('dy_last'), 2)} mm each at {lo['value']:+.1f} deg "
            f"({_mm(lo.get('width_end'), 0)} mm wide) and {_mm(hi.get('dy_last'), 2)} mm at "
            f"{hi['value']:+.1f} deg ({_mm(hi.get('width_end'), 0)} mm wide).")
    if math.isfinite(agree["lo"]):
        out.append(
            f"- **The width sets the climb per leap.** Where the plain channel climbs in the same "
            f"gait ({agree['lo']:.0f}-{agree['hi']:.0f} mm), the ledge runs gain what it gains at "
            f"their width to within {agree['ledge']:.2f} mm per leap, and the taper runs to "
            f"within {agree['taper']:.2f} mm. The leap keeps the drive's rhythm (half a forcing "
            "period) at every width; a wider channel makes the contact shorter and the flight "
            "longer, and the body leaves the wall moving up faster.")
    if widths:
        bad = [r for r in widths if not (r["status"] == "completed"
                                         and r.get("gait", "").endswith("climbing"))]
        carried = [r for r in taper + steps if r["outcome"] == "climbed"
                   and all(b.startswith("top") for b in r.get("impact_bodies", ["-"]))
                   and any(abs(1e3 * r["width_end"] - b["value"]) <= 2.5 for b in bad)]
        if bad:
            out.append(
                f"- **A start from rest is narrower in what it tolerates than the gait.** From "
                f"rest the plain channel does not climb at {_list_mm(bad)} mm; beyond "
                f"{_mm(reach, 1)} mm the released body cannot reach a wall at all. Yet "
                f"{len(carried)} taper or ledge runs end climbing at those widths, up to "
                f"{_mm(max((r['width_end'] for r in carried), default=math.nan), 0)} mm: a robot "
                "that arrives climbing keeps its gait as the width changes under it.")
    if steps:
        ok = [r for r in steps if r["outcome"] == "climbed"]
        bad = [r for r in steps if r["outcome"] != "climbed"]
        txt = "; ".join(f"{r['value']:+.0f} mm: {r['diagnosis']['label']}" for r in bad) or "none"
        out.append(f"- **Ledges**: {len(ok)} of {len(steps)} steps succeed; the failures: {txt}.")
    if pegs:
        parts = []
        for t in TIERS:
            rs = [r for r in pegs if r["tier"] == t]
            if rs:
                parts.append(f"{t} {sum(r['outcome'] == 'climbed' for r in rs)} of {len(rs)}")
        fails = [r for r in pegs if r.get("diagnosis")]
        causes = Counter(r["diagnosis"]["cause"] for r in fails)
        ctxt = "; ".join(f"{CAUSES.get(c, c)}: {n}" for c, n in causes.most_common()) or "none"
        top = sum(1 for r in fails if "top" in r["diagnosis"]["bodies"])
        out.append(
            f"- **Random pegs**: courses climbed: {', '.join(parts)}. The failures, by cause: "
            f"{ctxt}. In {top} of the {len(fails)} the peg meets the body's top edge or a top "
            "corner: the gait's corners work along the walls, where the pegs are, so the open "
            "middle of the channel does not help.")
    return "\n".join(out)


def taper_text(taper, plain, agree) -> str:
    if not taper:
        return ""
    out = []
    fails = [r for r in taper if r["outcome"] != "climbed"]
    early = [r for r in taper if r["status"] != "completed"]
    narrow, wide = _ends(taper)
    fl = [r for r in taper if r["status"] != "raised"]
    bodies = sorted({c for r in fl for c in r.get("impact_bodies", [])})
    if not early and not fails:
        head = f"None of the {len(taper)} runs stops early or misses the success criterion."
    else:
        head = (f"{len(early)} of the {len(taper)} runs stop early and {len(fails)} miss the "
                "success criterion.")
    where = ("the top corners" if bodies == ["top-left", "top-right"]
             else ", ".join(bodies) or "n/a")
    out.append(
        f"{head} Over the last leaps the runs land on {where} only, one landing and one "
        "lift-off per leap, as in the plain channel: the taper changes the size of the gait's "
        "steps, not its pattern.")
    if wide.get("status") == "raised" or plain.get("status") == "raised":
        return "\n".join(out)
    out.append("")
    out.append(
        "The climb per leap grows steeply with the width, and that is surprising: the robot "
        "jumps between the walls at the drive's rhythm, so a wider channel might be expected "
        "to cost height. The event log of the last leaps shows how it gains instead:")
    out.append("")
    out.append(gait_table([(f"taper {narrow['value']:+.1f} deg", narrow), ("plain", plain),
                           (f"taper {wide['value']:+.1f} deg", wide)]))
    out.append("")
    gp, gw = plain["gait_last"], wide["gait_last"]
    half = math.pi / preset_omega()
    dev = max(abs(r["leap_time_last"] - half) for r in taper if r["status"] != "raised")
    out.append(
        f"Every run keeps one leap per half forcing period ({1e3 * half:.1f} ms, to within "
        f"{1e3 * dev:.1f} ms), so the width does not make the leap longer: it changes how the "
        "leap's time is split. To reach the farther wall the body turns further "
        f"({gw['land_theta']:.2f} against {gp['land_theta']:.2f} rad at the landing), and it lands "
        f"later in the pendulum's swing, {_ms(gw.get('land_after_turn', math.nan))} ms after the "
        f"pendulum's turn instead of {_ms(gp.get('land_after_turn', math.nan))} ms, near the middle "
        f"of the swing (abs(phi) = {gw['land_phi']:.2f} rad) rather than near its end "
        f"({gp['land_phi']:.2f} rad). The CoM is still rising when it "
        f"lands ({gw['vy_before']:+.2f} m/s, against {gp['vy_before']:+.2f}), the landing sends "
        f"it up at {gw['vy_after']:+.2f} m/s ({gp['vy_after']:+.2f}), and the contact lasts "
        f"{1e3 * gw['contact_time']:.1f} ms instead of {1e3 * gp['contact_time']:.1f}: the body "
        f"leaves the wall at {gw['vy_liftoff']:+.2f} m/s instead of {gp['vy_liftoff']:+.2f}, and "
        f"the {1e3 * gw['flight_time']:.1f} ms flight gains {_mm(wide['flight_rise_last'], 1)} mm "
        f"where the plain channel's {1e3 * gp['flight_time']:.1f} ms flight loses "
        f"{_mm(-plain['flight_rise_last'], 1)} mm. Narrowing runs the other way: at "
        f"{narrow['value']:+.1f} deg the body leaves the wall moving down "
        f"({narrow['gait_last']['vy_liftoff']:+.2f} m/s) and gains "
        f"{_mm(narrow['dy_last'], 2)} mm per leap. The climb over the run compounds this: a "
        "widening run climbs faster, so it reaches the wider parts sooner.")
    if math.isfinite(agree["taper_mean_wide"]):
        out.append("")
        out.append(
            f"The leaning walls themselves matter little: the narrowing runs gain what the plain "
            f"channel of the same width gains to within {agree['taper_narrow']:.2f} mm per leap; "
            f"the widening ones gain slightly less than the plain channel of their landing "
            f"width ({-agree['taper_mean_wide']:.2f} mm per leap on average; section 3).")
    return "\n".join(out)


def steps_text(steps, agree) -> str:
    if not steps:
        return ""
    out = []
    inward = [r for r in steps if r["value"] > 0]
    outward = [r for r in steps if r["value"] < 0]
    fails = [r for r in steps if r["outcome"] != "climbed"]
    passed_in = [r for r in inward if r["outcome"] == "climbed"]
    if outward:
        ok = [r for r in outward if r["outcome"] == "climbed"]
        out.append(
            f"Outward steps: {len(ok)} of {len(outward)} succeed. The top corners, the only "
            "parts of the body that touch the walls in the gait, land on the wall above the "
            "ledge, and the gait climbs on at the wider channel's rate.")
    if inward:
        out.append("")
        out.append(
            f"Inward steps: {len(passed_in)} of {len(inward)} succeed"
            + (f", up to {max(r['value'] for r in passed_in):+.0f} mm" if passed_in else "")
            + ". An overhang's lower face is in the way of the top corner coming up along the "
              "wall; a small one is passed, the corner landing on the wall above it, and the "
              "gait carries on at the narrower channel's rate.")
    for r in fails:
        dg = r["diagnosis"]
        out.append("")
        out.append(f"- **{r['value']:+.0f} mm** ({dg['label']}): {dg['why']}. Feature: "
                   f"{dg['feature']}; body: {dg['bodies']}.")
    narrow = [r for r in fails if r["diagnosis"]["cause"] == "narrow"]
    if narrow:
        out.append("")
        out.append(
            "A ledge that is passed but leaves the channel too narrow is a failure of the "
            "width, not of the ledge: the taper runs show the same fall of the climb per leap "
            "as the channel narrows (section 3).")
    return "\n".join(out)


def width_table(widths) -> str:
    if not widths:
        return ""
    body = []
    for r in widths:
        if r["status"] == "raised":
            body.append([f"{r['value']:.0f}", "raised", "n/a", "n/a", "n/a", r["message"]])
            continue
        body.append([f"{r['value']:.0f}", r["status"], r.get("gait", "n/a"),
                     _mm(r.get("dy_leap", math.nan), 2), ", ".join(r.get("first_impacts", [])[:4])
                     or "none", ", ".join(r.get("impact_bodies", [])) or "none"])
    return table(["plain width d (mm)", "status", "gait (from rest)", "dy_leap (mm)",
                  "first landings", "landings, last leaps"], body, "lllrll")


def _and(items: list[str]) -> str:
    items = list(items)
    if len(items) <= 1:
        return "".join(items) or "none"
    return ", ".join(items[:-1]) + " and " + items[-1]


def _list_mm(rows: list[dict]) -> str:
    return _and([f"{r['value']:.0f}" for r in rows])


def width_text(taper, steps, widths, agree, reach, p) -> str:
    if not widths:
        return ""
    climbing = [r for r in widths if r["status"] == "completed" and r.get("gait", "").endswith("climbing")]
    bad = [r for r in widths if r not in climbing]
    W, _ = plain_curve(widths)
    out = []
    first = (f"From rest the plain channel climbs at {len(climbing)} of the {len(widths)} widths; "
             f"it does not at {_list_mm(bad)} mm.")
    if math.isfinite(agree["lo"]):
        first += (
            f" From {agree['lo']:.0f} to {agree['hi']:.0f} mm it climbs in the gait of the taper "
            "and ledge runs, landing on the top corners only, and they gain what it gains at "
            f"their width: the ledge runs to within {agree['ledge']:.2f} mm per leap, the taper "
            f"runs to within {agree['taper']:.2f} mm. The climb per leap is a property of the "
            "width, and a slow taper or a ledge moves the gait along it.")
    out.append(first)
    far = [r for r in bad if r["value"] / 1e3 > reach]
    near = [r for r in bad if r["value"] / 1e3 <= reach]
    if far:
        out.append("")
        out.append(
            f"Beyond {_mm(reach, 1)} mm the start itself fails. paper-sim's body is massless, so "
            "in flight the hinge mass and the bob are a free dumbbell; released from rest it has "
            "no angular momentum and keeps its direction, the pendulum upright, so the body only "
            f"counter-turns, theta = -phi, and its top corner reaches at most "
            f"L sin A + (W/2) cos A = {_mm(reach / 2, 1)} mm from the middle: at "
            f"{_list_mm(far)} mm it falls without touching a wall "
            "(the table's empty landings).")
    if near:
        out.append("")
        slow = [r for r in climbing if any(b.startswith("bottom") for b in r.get("impact_bodies", []))]
        found = [r for r in climbing if r not in slow
                 and any(str(b).startswith("bottom") for b in r.get("first_impacts", []))]
        out.append(
            f"At {_list_mm(near)} mm the first landings bring a bottom corner to a wall (the "
            "table's first landings), and the motion settles into another gait, one that keeps "
            "landing on the bottom corners as well, and there descends or falls"
            + (f"; at {_list_mm(slow)} mm that gait climbs, slowly" if slow else "")
            + (f"; at {_list_mm(found)} mm the first landings touch a bottom corner too, but the "
               "motion finds the top-corner gait" if found else "") + ".")
    got = [r for r in taper + steps if r["outcome"] == "climbed" and r.get("impact_bodies")
           and all(b.startswith("top") for b in r["impact_bodies"])]
    beyond = [r for r in got if any(abs(r["width_end"] * 1e3 - b["value"]) <= 2.5 for b in bad)
              or (len(W) and r["width_end"] * 1e3 > W[-1] + 2.5)]
    if beyond:
        ex = sorted(beyond, key=lambda r: r["width_end"])
        names = ", ".join(f"{r['label']} ({_mm(r['width_end'], 0)} mm)" for r in ex)
        out.append("")
        out.append(
            "The gait itself exists beyond those widths. These runs end climbing, landing on "
            f"the top corners only, at widths where a start from rest fails: {names}. A robot "
            "that arrives climbing keeps its gait as the width changes under it; which motion "
            "a channel ends in depends on how the robot entered it.")
    return "\n".join(out)


def pegs_tier_table(pegs, fates) -> str:
    body = []
    kinds = [k for k in MARKERS if any(r["outcome"] == k for r in pegs)]
    for t in TIERS:
        rs = [r for r in pegs if r["tier"] == t]
        if not rs:
            continue
        climbs = [r["climb"] for r in rs if r["status"] != "raised"]
        met = [f for f in fates if f["tier"] == t]
        passed = [f for f in met if f["fate"] == "passed"]
        body.append([t, str(len(rs))] + [str(sum(r["outcome"] == k for r in rs)) for k in kinds]
                    + [_m(float(np.median(climbs))) if climbs else "n/a",
                       f"{len(passed)} of {len(met)}",
                       _mm(max((f["reach"] for f in passed), default=math.nan), 1)])
    return table(["tier", "runs"] + kinds + ["median climb (m)", "pegs passed, of those reached",
                                            "largest reach passed (mm)"], body)


def failure_table(pegs) -> str:
    fails = [r for r in pegs if r["outcome"] != "climbed"]
    if not fails:
        return "No run failed."
    body = []
    for r in fails:
        dg = r["diagnosis"]
        body.append([r["tier"], str(int(r["value"])), r["status"], str(r.get("leaps", 0)),
                     _m(r.get("climb", math.nan)), _m(dg["height"]), dg["feature"], dg["bodies"],
                     dg["label"], dg["why"]])
    return table(["tier", "seed", "status", "leaps", "climb (m)", "at y (m)", "feature",
                  "body's feature", "cause", "why (from the events)"], body, "llllrrllll")


def pegs_text(pegs, fates) -> str:
    if not pegs:
        return ""
    out = []
    fails = [r for r in pegs if r["outcome"] != "climbed"]
    causes = Counter(r["diagnosis"]["cause"] for r in fails)
    out.append(
        f"{len(fails)} of {len(pegs)} courses fail: "
        + ("; ".join(f"{CAUSES.get(c, c)}: {n}" for c, n in causes.most_common()) or "none") + ".")
    out.append("")
    out.append(
        "The open middle of the channel does not help because the gait does not climb up the "
        "middle. Each contact pins a top corner to a wall and each flight swings the other top "
        "corner across to the other wall, so the top corners and the top edge sweep the strip "
        "along each wall where the pegs stand. The event log shows three ways a peg there ends "
        "the climb:")
    out.append("")
    out.append(
        "- **struck from below**: the top edge, or a top corner, meets the peg's underside as "
        "the body turns toward the wall; the impulse pushes the body down, the leap gains "
        "nothing, and the next leaps repeat it (a stall);")
    out.append(
        "- **landed on, never passed**: the corner or the side lands on the peg, which then "
        "stands in for the wall (the impulse pushes up, as the wall's does), but it holds the "
        "body at the same height every leap on that side, and the way to the wall above is "
        "blocked by the peg itself;")
    out.append(
        "- **inconsistent contact**: the top edge, struck from below, slides along the peg's "
        "underside while the body turns; with the paper's unbounded friction no contact state "
        "is consistent (sticking needs the peg to pull, separating drives the edge into it), "
        "and the run stops.")
    passed = [f for f in fates if f["fate"] == "passed"]
    stopped = [f for f in fates if f["fate"] == "stopped"]
    if passed and stopped:
        out.append("")
        smin = min(f["reach"] for f in stopped)
        over = [f for f in passed if f["reach"] >= smin]

        struck = [f for f in passed if f["struck"] > 0]
        rates = []
        for t in TIERS:
            reached = [f for f in fates if f["tier"] == t]
            if reached:
                rates.append(f"{sum(f['fate'] == 'stopped' for f in reached)} of {len(reached)} "
                             f"on the {t} courses")
        out.append(
            "Neither a peg's reach nor the way the body first meets it decides whether it stops "
            f"the climb. The pegs that stopped one reach {_mm(smin)}-"
            f"{_mm(max(f['reach'] for f in stopped))} mm into the channel, while {len(over)} of "
            f"the {len(passed)} pegs passed reach at least {_mm(smin)} mm (up to "
            f"{_mm(max(f['reach'] for f in passed))} mm); and {len(struck)} of the pegs passed "
            f"were struck from below at least once (up to {max((f['struck'] for f in struck), default=0)} "
            "times) before the body got past them. The drive does not react to a blow, so "
            "whether the top gets past a peg depends on where the peg stands relative to the "
            "gait's landings when the body arrives; a bigger peg is a bigger target, and the "
            f"share of the pegs reached that stop the climb grows with the tier: "
            f"{'; '.join(rates)}.")
    incons = [r for r in pegs if r["outcome"] == "inconsistent"]
    if incons:
        from dynaclimb.model.rules import MU_LIMIT

        before = sum(1 for r in incons if r.get("painleve", 0) > 0)
        out.append("")
        out.append(
            f"Of the {len(incons)} inconsistent ends, {before} came after the run had already "
            "needed the large-mu slide for some contacts (at mu = inf the solver slides a "
            f"contact with mu = {MU_LIMIT:g} where no sticking state is consistent; "
            "`docs/compiled-engine.md`): the top edge pressed up under a peg while the body "
            "turns is where rigid contact with the paper's unbounded friction runs out of "
            "answers. This study keeps mu = inf throughout; the status's own advice is a "
            "finite `contact.mu`.")
    easy = [r for r in pegs if r["tier"] == "easy"]
    if easy and all(r["outcome"] == "climbed" for r in easy):
        emax = max((f["reach"] for f in fates if f["tier"] == "easy"), default=math.nan)
        out.append("")
        out.append(
            f"Every easy course is climbed: a peg of 2 mm reaching at most {_mm(emax)} mm into "
            "the channel is a bump the landing corner sits on or passes.")
    return "\n".join(out)


# ------------------------------------------------------------------------------------------

def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--leaps", type=int, default=40, help="leaps per run (default 40)")
    ap.add_argument("--seeds", type=int, default=10, help="peg courses per tier (default 10)")
    ap.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--out", type=Path, default=ROOT / "docs",
                    help="directory of the page; figures go to OUT/img (default docs)")
    ap.add_argument("--records", type=Path, default=None,
                    help="also write every run's record to this JSON file")
    a = ap.parse_args(argv)
    if a.leaps < 2 or a.seeds < 0 or a.workers < 1:
        ap.error("--leaps must be >= 2, --seeds >= 0 and --workers >= 1")
    cmd = COMMAND
    extra = [f"--{k} {v}" for k, v, d in (("leaps", a.leaps, 40), ("seeds", a.seeds, 10),
                                          ("workers", a.workers, 2)) if v != d]
    if extra:
        cmd += " " + " ".join(extra)
    res = run_study(a.out, leaps=a.leaps, seeds=a.seeds, workers=a.workers, command=cmd,
                    records=a.records)
    print(f"wrote {res.page} and {len(res.figures)} figures in {res.wall_time:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
