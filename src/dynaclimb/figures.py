"""The paper's figures (Figs. 3, 5, 6, 7, 9) and a time-series panel; plotting only, no physics.

Every function takes one or two :class:`~dynaclimb.trajectory.Trajectory` objects (it
never runs a simulation) and returns a :class:`matplotlib.figure.Figure`, built without
``pyplot`` so it works headless and never touches the caller's backend.  All figures
share one look: :data:`STYLE` (a small rcParams dict applied with
``matplotlib.rc_context`` while a figure is built, never globally) and the phase
encodings of :data:`PHASE_LINES` / :data:`PHASE_SHADING`, which tell the phases apart by
line style, width and hatching, so the figures read in black and white.

==================  ==========================================================================
function            figure
==================  ==========================================================================
``fig3_gaits``      the main body traced over time: (a) single support, (b) double support
``fig5_phase``      phase plots of one steady cycle, (a) theta vs theta_dot, (b) phi vs phi_dot,
                    tick marks every 10 ms along the curves
``fig6_phases``     the body's phase plot close up, impact / stance / flight marked
``fig7_com``        the CoM during two leaps beside the closed-form parabola, eqs. (4)-(8)
``fig9_filmstrip``  one full cycle in frames, and the configuration after each of nine cycles
``fig_timeseries``  CoM height, theta, phi, wall forces and motor torque, phases shaded
==================  ==========================================================================

Artists carry a ``gid`` (and axes a ``label``) so that tests and scripts can find what a
figure shows; each function's docstring lists them.

Fig. 7's closed-form parabola is launched from the *simulated* lift-off point (the CoM
at the last lift-off before each leap) with eq. (4)'s velocity and runs for eq. (8)'s
flight time T; the paper does not say where its Fig. 7 curve starts.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Patch, Polygon

from . import analytic, metrics, model
from .params import ParameterError
from .plots import RECTANGLE_ORDER, save_figure
from .trajectory import Trajectory

__all__ = [
    "STYLE",
    "PHASE_LINES",
    "PHASE_SHADING",
    "phase_of",
    "interpolate",
    "leaps_per_cycle",
    "cycle_window",
    "tick_times",
    "RobotArtist",
    "robot_extent",
    "closed_form_leaps",
    "fig3_gaits",
    "fig5_phase",
    "fig6_phases",
    "fig7_com",
    "fig9_filmstrip",
    "fig_timeseries",
    "paper_figures",
    "write_figures",
]

STYLE: dict[str, Any] = {
    "font.size": 9.0,
    "axes.titlesize": 9.5,
    "axes.labelsize": 9.0,
    "legend.fontsize": 7.5,
    "legend.frameon": False,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "axes.linewidth": 0.8,
    "lines.linewidth": 1.2,
    "lines.markersize": 4.0,
    "grid.color": "0.88",
    "grid.linewidth": 0.5,
    "hatch.linewidth": 0.6,
    "axes.prop_cycle": matplotlib.cycler(color=["black", "0.35", "0.6"]),
    "svg.fonttype": "path",
}
"""rcParams every figure of this module is built under (``matplotlib.rc_context``)."""

PHASE_LINES: dict[str, dict[str, Any]] = {
    "flight": dict(color="0.3", linewidth=1.0, linestyle=(0, (4.0, 2.0))),
    "stance": dict(color="black", linewidth=2.4, linestyle="-"),
    "two-point": dict(color="black", linewidth=2.4, linestyle=(0, (6.0, 1.5, 1.5, 1.5))),
    "wedged": dict(color="0.45", linewidth=3.2, linestyle=(0, (1.0, 1.0))),
    "impact": dict(color="black", linewidth=1.2, linestyle=(0, (1.0, 1.5))),
}
"""Line style of each phase in the phase plots (black and white: style and width, not hue)."""

PHASE_SHADING: dict[str, dict[str, Any]] = {
    "flight": dict(facecolor="0.9", edgecolor="none"),
    "two-point": dict(facecolor="none", edgecolor="0.5", hatch="xxx", linewidth=0.0),
    "wedged": dict(facecolor="none", edgecolor="0.5", hatch="////", linewidth=0.0),
}
"""Background of each phase in the time series (stance is left white)."""

_FORMATS = ("png", "svg")


def _styled(fn: Callable[..., Figure]) -> Callable[..., Figure]:
    """Build the figure under :data:`STYLE` (rc_context: no global rcParams change)."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Figure:
        with matplotlib.rc_context(STYLE):
            return fn(*args, **kwargs)

    return wrapper


def phase_of(label: str) -> str:
    """The phase of a mode label: flight, stance, two-point or wedged."""
    for kind in ("flight", "stance", "two-point", "wedged"):
        if label.startswith(kind):
            return kind
    return "stance"


def _require_samples(traj: Trajectory) -> None:
    if len(traj.t) == 0:
        raise ValueError("the trajectory has no samples (it was simulated with record=False); "
                         "simulate with record=True to plot it")


def interpolate(traj: Trajectory, times: Iterable[float]) -> tuple[np.ndarray, np.ndarray]:
    """(q, q_dot) at ``times`` by linear interpolation of the dense samples.

    At an event time, where the samples hold the state before and after, the state
    after is returned.  Times outside the samples are clipped to the first / last one.
    """
    _require_samples(traj)
    t = np.asarray(traj.t, dtype=float)
    times = np.atleast_1d(np.asarray(list(times) if not isinstance(times, np.ndarray) else times,
                                     dtype=float))
    i = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 1)
    j = np.minimum(i + 1, len(t) - 1)
    span = t[j] - t[i]
    w = np.where(span > 0, (times - t[i]) / np.where(span > 0, span, 1.0), 0.0)
    w = np.clip(w, 0.0, 1.0)[:, None]
    q = (1 - w) * traj.q[i] + w * traj.q[j]
    qd = (1 - w) * traj.qd[i] + w * traj.qd[j]
    return q, qd


def leaps_per_cycle(traj: Trajectory) -> int:
    """Leaps after which the steady motion repeats exactly (mirror images not counted as equal).

    The steady period n of :func:`dynaclimb.metrics.summarize` counts mirror-normalised
    leaps; the state itself repeats after n leaps when n is even and after 2n when n is
    odd (the symmetric period-1 gait: one forcing period, two leaps).  2 when no steady
    gait was found.
    """
    n = metrics.summarize(traj).period
    if n <= 0:
        return 2
    return n if n % 2 == 0 else 2 * n


def cycle_window(traj: Trajectory, cycles: int = 1, *, end: int | None = None) -> tuple[float, float]:
    """(t0, t1) of ``cycles`` whole cycles, impact to impact, ending with leap ``end``.

    ``end`` indexes :func:`dynaclimb.metrics.leap_table` (default: the last completed
    leap).  With fewer leaps than asked, the window starts at the first leap.  Raises
    ``ValueError`` when the trajectory has no completed leap.
    """
    rows = metrics.leap_table(traj)
    if not rows:
        raise ValueError("the trajectory has no completed leap to take a cycle from")
    m = leaps_per_cycle(traj) * max(int(cycles), 1)
    last = len(rows) - 1 if end is None else (end % len(rows))
    first = max(last - m + 1, 0)
    return float(rows[first]["t_start"]), float(rows[last]["t_end"])


def tick_times(t0: float, t1: float, every: float = 0.01) -> np.ndarray:
    """t0, t0 + every, ... up to t1: the times of the tick marks along a phase curve (s)."""
    n = int(math.floor((t1 - t0) / every + 1e-9))
    return t0 + every * np.arange(n + 1)


def _window_indices(traj: Trajectory, window: tuple[float, float]) -> np.ndarray:
    t = np.asarray(traj.t)
    idx = np.flatnonzero((t >= window[0]) & (t <= window[1]))
    if idx.size < 2:
        raise ValueError(f"the window {window} holds fewer than two samples")
    return idx


def _labels(traj: Trajectory) -> np.ndarray:
    return np.array([phase_of(traj.modes[m]) for m in traj.mode], dtype=object)


def _runs(values: np.ndarray) -> list[tuple[int, int, Any]]:
    """(first, last, value) of each run of equal consecutive values."""
    out = []
    start = 0
    for k in range(1, len(values) + 1):
        if k == len(values) or values[k] != values[start]:
            out.append((start, k - 1, values[start]))
            start = k
    return out


def _walls(ax, d: float, y_lo: float, y_hi: float, *, width: float) -> None:
    """The two walls as thick lines with hatched solid beyond (gid ``walls``)."""
    for sgn in (-1.0, 1.0):
        ax.fill_betweenx([y_lo, y_hi], sgn * d / 2, sgn * (d / 2 + width), facecolor="0.92",
                         edgecolor="0.55", hatch="////", linewidth=0.0, zorder=0)
    ax.vlines([-d / 2, d / 2], y_lo, y_hi, colors="black", linewidths=1.6, gid="walls", zorder=3)


def _outline(q: np.ndarray, robot) -> np.ndarray:
    pts = model.corner_positions(np.asarray(q, dtype=float), robot)[list(RECTANGLE_ORDER)]
    return np.vstack([pts, pts[:1]])


class RobotArtist:
    """The robot drawn on an axes (body rectangle, pendulum rod and bob, hinge); ``update(q)``.

    Used by :func:`fig9_filmstrip` and by :mod:`dynaclimb.animate`, which moves the same
    artists frame by frame.  gids: ``body``, ``pendulum``, ``bob``, ``hinge``.
    """

    def __init__(self, ax, robot, q: np.ndarray, *, zorder: int = 5) -> None:
        self.robot = robot
        scale = max(robot.W, 1e-3)
        self.body = Polygon(_outline(q, robot)[:-1], closed=True, facecolor="0.8", edgecolor="black",
                            linewidth=1.0, hatch="...", zorder=zorder, gid="body")
        ax.add_patch(self.body)
        (self.rod,) = ax.plot([], [], color="black", linewidth=1.4, solid_capstyle="round",
                              zorder=zorder + 1, gid="pendulum")
        self.bob = Circle((0.0, 0.0), radius=0.12 * scale, facecolor="black", edgecolor="black",
                          zorder=zorder + 2, gid="bob")
        ax.add_patch(self.bob)
        (self.hinge,) = ax.plot([], [], linestyle="none", marker="o", markersize=3.5,
                                markerfacecolor="white", markeredgecolor="black",
                                zorder=zorder + 3, gid="hinge")
        self.update(q)

    def update(self, q: np.ndarray) -> None:
        """Move the artists to configuration ``q`` = (x, y, theta, phi)."""
        q = np.asarray(q, dtype=float)
        self.body.set_xy(_outline(q, self.robot)[:-1])
        psi = q[2] + q[3]
        bob = q[:2] + self.robot.l_p * np.array([math.sin(psi), math.cos(psi)])
        self.rod.set_data([q[0], bob[0]], [q[1], bob[1]])
        self.bob.center = (float(bob[0]), float(bob[1]))
        self.hinge.set_data([q[0]], [q[1]])


def robot_extent(q: np.ndarray, robot) -> np.ndarray:
    """(x_min, x_max, y_min, y_max) of body and bob at ``q`` (m)."""
    q = np.asarray(q, dtype=float)
    psi = q[2] + q[3]
    bob = q[:2] + robot.l_p * np.array([math.sin(psi), math.cos(psi)])
    pts = np.vstack([_outline(q, robot), bob])
    r = 0.12 * max(robot.W, 1e-3)
    return np.array([pts[:, 0].min() - r, pts[:, 0].max() + r, pts[:, 1].min() - r,
                     pts[:, 1].max() + r])


# -- Fig. 3 -------------------------------------------------------------------------------------

def _gait_name(traj: Trajectory, idx: np.ndarray) -> str:
    phases = set(_labels(traj)[idx])
    if "two-point" in phases:
        return "double support (two-point)"
    if "wedged" in phases:
        return "wedged between the walls"
    return "single support (purely dynamic)"


def _trace_panel(ax, traj: Trajectory, window: tuple[float, float], every: float, title: str) -> None:
    p = traj.params
    robot, d = p.robot, p.channel.d
    idx = _window_indices(traj, window)
    t = traj.t[idx]
    times = np.arange(t[0], t[-1] + 1e-12, every)
    q_at, _ = interpolate(traj, times)
    outlines = np.array([_outline(qi, robot) for qi in q_at])
    shade = np.linspace(0.75, 0.0, len(times)) if len(times) > 1 else np.array([0.0])
    ax.add_collection(LineCollection(list(outlines), colors=[str(s) for s in shade],
                                     linewidths=0.6, gid="body_outlines", zorder=2))
    com = traj.com()[idx]
    ax.plot(com[:, 0], com[:, 1], color="black", linewidth=1.0, linestyle=(0, (4.0, 2.0)),
            gid="com_path", zorder=4)
    pts = np.concatenate([outlines.reshape(-1, 2), com])
    y_lo, y_hi = float(pts[:, 1].min()), float(pts[:, 1].max())
    pad = 0.04 * max(y_hi - y_lo, d)
    _walls(ax, d, y_lo - pad, y_hi + pad, width=0.15 * d)
    ax.set_xlim(-d / 2 - 0.15 * d, d / 2 + 0.15 * d)
    ax.set_ylim(y_lo - pad, y_hi + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)


@_styled
def fig3_gaits(dynamic: Trajectory, two_point: Trajectory, *, cycles: int = 2,
               trace_every: float | None = None) -> Figure:
    """Fig. 3 style: the main body traced over ``cycles`` steady cycles of two gaits.

    (a) ``dynamic`` (the paper: purely dynamic, single support), (b) ``two_point`` (the
    paper: double support, a longer pendulum).  Each panel's title names the gait the
    trajectory actually shows in its window (from its mode labels).  The body is drawn
    every ``trace_every`` seconds (default: a 12th of the forcing period), light to dark
    as time goes on.  Axes labels ``fig3a``, ``fig3b``; gids ``walls``,
    ``body_outlines``, ``com_path``.
    """
    fig = Figure(figsize=(8.0, 5.4), layout="constrained")
    axes = fig.subplots(1, 2)
    for ax, traj, tag in zip(axes, (dynamic, two_point), "ab"):
        _require_samples(traj)
        ax.set_label(f"fig3{tag}")
        window = cycle_window(traj, cycles)
        every = trace_every or (2 * math.pi / traj.params.drive.omega) / 12
        idx = _window_indices(traj, window)
        r = traj.params.robot
        title = (f"({tag}) {traj.params.name}: {_gait_name(traj, idx)}\n"
                 f"W = {r.W:g} m, l_p = {r.l_p:g} m, d = {traj.params.channel.d:g} m")
        _trace_panel(ax, traj, window, every, title)
    fig.legend(handles=[Line2D([], [], color="0.4", linewidth=0.6, label="body, light to dark in time"),
                        Line2D([], [], color="black", linestyle=(0, (4.0, 2.0)), label="CoM path")],
               loc="outside lower center", ncols=2)
    return fig


# -- Fig. 5 -------------------------------------------------------------------------------------

def _tick_segments(ax, xy: np.ndarray, curve: np.ndarray, size: float = 0.018) -> np.ndarray:
    """Short segments across ``curve`` at the points ``xy`` (length ``size`` of the axes)."""
    x_lo, x_hi = ax.get_xlim()
    y_lo, y_hi = ax.get_ylim()
    sx, sy = (x_hi - x_lo) or 1.0, (y_hi - y_lo) or 1.0
    segs = []
    cu = np.column_stack([(curve[:, 0] - x_lo) / sx, (curve[:, 1] - y_lo) / sy])
    for x, y in xy:
        u = np.array([(x - x_lo) / sx, (y - y_lo) / sy])
        k = int(np.argmin(np.sum((cu - u) ** 2, axis=1)))
        a, b = cu[max(k - 1, 0)], cu[min(k + 1, len(cu) - 1)]
        tangent = b - a
        norm = float(np.hypot(*tangent))
        normal = np.array([-tangent[1], tangent[0]]) / norm if norm > 0 else np.array([0.0, 1.0])
        p0, p1 = u - 0.5 * size * normal, u + 0.5 * size * normal
        segs.append([(x_lo + p0[0] * sx, y_lo + p0[1] * sy), (x_lo + p1[0] * sx, y_lo + p1[1] * sy)])
    return np.array(segs)


def _phase_panel(ax, traj, idx, col: int, every: float, name: str, unit_rate: str) -> None:
    x, y = traj.q[idx, col], traj.qd[idx, col]
    ax.plot(x, y, color="black", linewidth=1.1, gid=f"{name}_phase", zorder=3)
    ax.margins(0.06)
    ax.autoscale_view()
    ax.set_xlim(ax.get_xlim())
    ax.set_ylim(ax.get_ylim())
    times = tick_times(traj.t[idx[0]], traj.t[idx[-1]], every)
    q_at, qd_at = interpolate(traj, times)
    pts = np.column_stack([q_at[:, col], qd_at[:, col]])
    segs = _tick_segments(ax, pts, np.column_stack([x, y]))
    ax.add_collection(LineCollection(list(segs), colors="black", linewidths=1.0, gid="ticks", zorder=4))
    ax.plot(pts[:1, 0], pts[:1, 1], linestyle="none", marker="o", markerfacecolor="white",
            markeredgecolor="black", markersize=5, gid="start", zorder=5)
    ax.grid(True)
    ax.axhline(0.0, color="0.6", linewidth=0.5, zorder=1)
    ax.axvline(0.0, color="0.6", linewidth=0.5, zorder=1)


@_styled
def fig5_phase(traj: Trajectory, *, window: tuple[float, float] | None = None,
               tick_every: float = 0.01) -> Figure:
    """Fig. 5: phase plots of one steady cycle, (a) body theta vs theta_dot, (b) pendulum phi vs phi_dot.

    ``window`` (t0, t1) defaults to the last whole cycle (:func:`cycle_window`).  The
    curves are the trajectory's samples in the window (impacts show as jumps in the
    rate); tick marks cross them every ``tick_every`` seconds (the paper: 10 ms) at
    :func:`tick_times`, and a circle marks the start.  Axes labels ``body``,
    ``pendulum``; gids ``theta_phase`` / ``phi_phase``, ``ticks`` (LineCollection whose
    segment midpoints are the tick points), ``start``.
    """
    _require_samples(traj)
    window = window or cycle_window(traj)
    idx = _window_indices(traj, window)
    fig = Figure(figsize=(9.0, 4.2), layout="constrained")
    ab, ap = fig.subplots(1, 2)
    ab.set_label("body")
    ap.set_label("pendulum")
    _phase_panel(ab, traj, idx, 2, tick_every, "theta", "rad/s")
    _phase_panel(ap, traj, idx, 3, tick_every, "phi", "rad/s")
    ab.set_xlabel(r"$\theta$ (rad)")
    ab.set_ylabel(r"$\dot\theta$ (rad/s)")
    ab.set_title("(a) main body")
    ap.set_xlabel(r"$\varphi$ (rad)")
    ap.set_ylabel(r"$\dot\varphi$ (rad/s)")
    ap.set_title("(b) pendulum")
    fig.suptitle(f"{traj.params.name}: one cycle, t = {window[0]:.4f} .. {window[1]:.4f} s; "
                 f"ticks every {tick_every * 1e3:g} ms", fontsize=9.5)
    return fig


# -- Fig. 6 -------------------------------------------------------------------------------------

@_styled
def fig6_phases(traj: Trajectory, *, window: tuple[float, float] | None = None) -> Figure:
    """Fig. 6: the body's phase plot (theta, theta_dot) close up, the three phases marked.

    ``window`` defaults to the last completed leap, impact to impact: the impact, the
    stance on that wall, the flight to the other wall and its impact.  Phases come from
    the trajectory's mode labels (stance, two-point, wedged, flight: one line per run of
    samples, gid = the phase name; a run of one sample, such as the state just before
    the window's first impact, is left to the impact's marker) and from its event log
    (``impact``: a segment from the state before to the state after each impact event;
    ``liftoff``: markers at lift-off events).  Axes label ``closeup``.
    """
    _require_samples(traj)
    if window is None:
        rows = metrics.leap_table(traj)
        if not rows:
            raise ValueError("the trajectory has no completed leap to show")
        window = (float(rows[-1]["t_start"]), float(rows[-1]["t_end"]))
    idx = _window_indices(traj, window)
    labels = _labels(traj)[idx]
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    ax = fig.add_subplot(label="closeup")
    shown: set[str] = set()
    for a, b, phase in _runs(labels):
        sel = idx[a:b + 1]
        if len(sel) < 2:
            continue
        ax.plot(traj.q[sel, 2], traj.qd[sel, 2], gid=phase, zorder=3, **PHASE_LINES[phase])
        shown.add(phase)
        mid = sel[len(sel) // 2]
        ax.annotate(phase, (traj.q[mid, 2], traj.qd[mid, 2]), xytext=(6, 6),
                    textcoords="offset points", fontsize=8, style="italic")
    impacts = [e for e in traj.events if e.kind == "impact" and window[0] <= e.t <= window[1]]
    for e in impacts:
        ax.plot([e.q_before[2], e.q_after[2]], [e.qd_before[2], e.qd_after[2]], gid="impact",
                zorder=4, **PHASE_LINES["impact"])
        ax.plot([e.q_before[2]], [e.qd_before[2]], linestyle="none", marker="v", markersize=6,
                markerfacecolor="white", markeredgecolor="black", gid="impact_before", zorder=5)
        right = e.q_before[2] > 0
        ax.annotate(f"impact\n({e.corner},\n{e.wall} wall)",
                    (0.5 * (e.q_before[2] + e.q_after[2]), 0.5 * (e.qd_before[2] + e.qd_after[2])),
                    xytext=(-6 if right else 6, 0), textcoords="offset points", fontsize=8,
                    style="italic", ha="right" if right else "left", va="center")
    lifts = [e for e in traj.events if e.kind == "liftoff" and window[0] <= e.t <= window[1]]
    if lifts:
        ax.plot([e.q_before[2] for e in lifts], [e.qd_before[2] for e in lifts], linestyle="none",
                marker="^", markersize=6, markerfacecolor="black", markeredgecolor="black",
                gid="liftoff", zorder=5)
    handles = [Line2D([], [], label=ph, **PHASE_LINES[ph]) for ph in
               ("impact", "stance", "two-point", "wedged", "flight") if ph in shown or
               (ph == "impact" and impacts)]
    handles.append(Line2D([], [], linestyle="none", marker="v", markerfacecolor="white",
                          markeredgecolor="black", label="state before impact"))
    if lifts:
        handles.append(Line2D([], [], linestyle="none", marker="^", markerfacecolor="black",
                              markeredgecolor="black", label="lift-off"))
    ax.legend(handles=handles, loc="upper center")
    ax.grid(True)
    ax.axhline(0.0, color="0.6", linewidth=0.5, zorder=1)
    ax.set_xlabel(r"$\theta$ (rad)")
    ax.set_ylabel(r"$\dot\theta$ (rad/s)")
    ax.set_title(f"{traj.params.name}: one leap, t = {window[0]:.4f} .. {window[1]:.4f} s")
    return fig


# -- Fig. 7 -------------------------------------------------------------------------------------

def closed_form_leaps(traj: Trajectory, window: tuple[float, float], samples: int = 100
                      ) -> list[dict[str, Any]]:
    """The closed-form CoM parabola of each lift-off in ``window``, from the simulated lift-off.

    Each item: ``t`` (the lift-off time), ``x0`` (the CoM there), ``direction`` (+1 away
    from the left wall, -1 from the right), ``s`` (times after lift-off, 0 .. T of eq. 8)
    and ``path`` ((samples, 2) CoM positions, eqs. 4-6).  Empty when eq. (10) has no
    solution for the parameters.
    """
    try:
        cf = analytic.closed_form(traj.params)
    except ParameterError:
        return []
    robot = traj.params.robot
    out = []
    for e in traj.events:
        if e.kind != "liftoff" or not (window[0] <= e.t <= window[1]) or e.mode_after != "flight":
            continue
        x0 = model.com(np.asarray(e.q_before), robot)
        direction = 1.0 if e.wall == "left" else -1.0
        s = np.linspace(0.0, cf.flight_time, samples)
        dx, dy = cf.com_path(s)
        out.append(dict(t=e.t, x0=x0, direction=direction, s=s,
                        path=np.column_stack([x0[0] + direction * dx, x0[1] + dy])))
    return out


@_styled
def fig7_com(traj: Trajectory, *, leaps: int = 2, window: tuple[float, float] | None = None) -> Figure:
    """Fig. 7: the CoM during ``leaps`` leaps, full simulation beside the closed form.

    The full model's CoM (gid ``com_full``) over the last ``leaps`` leaps (or ``window``),
    and for each lift-off in it the closed-form parabola of eqs. (4), (5), (6) over eq.
    (8)'s flight time, launched from the simulated lift-off CoM (gid
    ``com_closed_form``, :func:`closed_form_leaps`).  Lift-offs (gid ``liftoff``) and
    impacts (gid ``impact``) are marked.  Axes label ``com``.
    """
    _require_samples(traj)
    if window is None:
        rows = metrics.leap_table(traj)
        if not rows:
            raise ValueError("the trajectory has no completed leap to show")
        first = rows[max(len(rows) - leaps, 0)]
        window = (float(first["t_start"]), float(rows[-1]["t_end"]))
    idx = _window_indices(traj, window)
    robot, d = traj.params.robot, traj.params.channel.d
    com = traj.com()[idx]
    fig = Figure(figsize=(7.0, 4.6), layout="constrained")
    ax = fig.add_subplot(label="com")
    ax.plot(com[:, 0], com[:, 1], color="black", linewidth=1.6, gid="com_full",
            label="full simulation")
    parabolas = closed_form_leaps(traj, window)
    for k, leap in enumerate(parabolas):
        ax.plot(leap["path"][:, 0], leap["path"][:, 1], color="black", linewidth=1.2,
                linestyle=(0, (5.0, 2.5)), gid="com_closed_form",
                label="closed form, eqs. (4)-(8), from the lift-off" if k == 0 else None)
    lifts = [e for e in traj.events if e.kind == "liftoff" and window[0] <= e.t <= window[1]]
    if lifts:
        pts = np.array([model.com(np.asarray(e.q_before), robot) for e in lifts])
        ax.plot(pts[:, 0], pts[:, 1], linestyle="none", marker="^", markerfacecolor="black",
                markeredgecolor="black", gid="liftoff", label="lift-off")
    imps = [e for e in traj.events if e.kind == "impact" and window[0] <= e.t <= window[1]]
    if imps:
        pts = np.array([model.com(np.asarray(e.q_after), robot) for e in imps])
        ax.plot(pts[:, 0], pts[:, 1], linestyle="none", marker="v", markerfacecolor="white",
                markeredgecolor="black", gid="impact", label="impact")
    ax.axvline(-d / 2, color="black", linewidth=1.6, gid="walls")
    ax.axvline(d / 2, color="black", linewidth=1.6)
    ax.set_xlim(-d / 2 - 0.05 * d, d / 2 + 0.05 * d)
    ax.grid(True)
    ax.set_xlabel("CoM x (m)")
    ax.set_ylabel("CoM y (m)")
    note = "" if parabolas else " (eq. 10 has no solution: no closed form)"
    ax.set_title(f"{traj.params.name}: the CoM during {leaps} leaps{note}")
    ax.legend(loc="best")
    return fig


# -- Fig. 9 -------------------------------------------------------------------------------------

def _frame_panel(ax, traj: Trajectory, q: np.ndarray, xlim, ylim, title: str, show_y: bool) -> None:
    d = traj.params.channel.d
    _walls(ax, d, ylim[0], ylim[1], width=xlim[1] - d / 2)
    RobotArtist(ax, traj.params.robot, q)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal", adjustable="box")
    ax.set_title(title, fontsize=7.5)
    ax.set_xticks([-d / 2, 0.0, d / 2])
    ax.tick_params(labelsize=6.5)
    ax.set_xlabel("x (m)", fontsize=7)
    if show_y:
        ax.set_ylabel("y (m)", fontsize=7)
    else:
        ax.tick_params(labelleft=False)


@_styled
def fig9_filmstrip(traj: Trajectory, *, frames: int = 8, cycles: int = 9) -> Figure:
    """Fig. 9 style: one full cycle in ``frames`` frames (top row), and the configuration
    at the end of each of ``cycles`` consecutive cycles (bottom row).

    The cycles are the last ``cycles`` whole cycles of the run (fewer if it has fewer);
    the top row shows the first of them.  Each row shares one height scale, so the climb
    shows.  Axes labels ``cycle-k`` (top) and ``end-k`` (bottom); robot gids as in
    :class:`RobotArtist`.  Frame times are written in the panel titles.
    """
    _require_samples(traj)
    rows = metrics.leap_table(traj)
    if not rows:
        raise ValueError("the trajectory has no completed leap to show")
    m = leaps_per_cycle(traj)
    n_cycles = max(min(cycles, len(rows) // m), 1)
    first = len(rows) - n_cycles * m
    starts = [float(rows[first + k * m]["t_start"]) for k in range(n_cycles)]
    ends = [float(rows[first + k * m + m - 1]["t_end"]) for k in range(n_cycles)]
    film_t = np.linspace(starts[0], ends[0], frames, endpoint=False)
    q_film, _ = interpolate(traj, film_t)
    q_end, _ = interpolate(traj, np.array(ends) - 1e-9)  # the state just before the cycle's impact
    robot, d = traj.params.robot, traj.params.channel.d
    ext = np.array([robot_extent(qi, robot) for qi in np.vstack([q_film, q_end])])
    half_w = max(float(np.max(np.abs(ext[:, :2]))), d / 2) * 1.05
    ncols = max(frames, n_cycles)

    def ylim_of(e):
        lo, hi = float(e[:, 2].min()), float(e[:, 3].max())
        pad = 0.05 * (hi - lo)
        return lo - pad, hi + pad

    yl_film = ylim_of(ext[:frames])
    yl_end = ylim_of(ext[frames:])
    panel_w = 1.2
    heights = [panel_w * (yl[1] - yl[0]) / (2 * half_w) for yl in (yl_film, yl_end)]
    fig = Figure(figsize=(panel_w * ncols + 0.6, sum(heights) + 2.0), layout="constrained")
    grid = fig.add_gridspec(2, ncols, height_ratios=heights)
    for k in range(frames):
        ax = fig.add_subplot(grid[0, k], label=f"cycle-{k}")
        _frame_panel(ax, traj, q_film[k], (-half_w, half_w), yl_film,
                     f"{(film_t[k] - film_t[0]) * 1e3:.1f} ms", k == 0)
    for k in range(n_cycles):
        ax = fig.add_subplot(grid[1, k], label=f"end-{k}")
        _frame_panel(ax, traj, q_end[k], (-half_w, half_w), yl_end,
                     f"end of cycle {k + 1}\nt = {ends[k]:.3f} s", k == 0)
    period_ms = (ends[0] - starts[0]) * 1e3
    fig.suptitle(f"{traj.params.name}: top, one cycle ({period_ms:.1f} ms, {m} leaps) from "
                 f"t = {starts[0]:.3f} s; bottom, the end of {n_cycles} consecutive cycles",
                 fontsize=9.5)
    return fig


# -- time series --------------------------------------------------------------------------------

def _shade_phases(ax, traj: Trajectory, idx: np.ndarray) -> set[str]:
    t = traj.t
    shown = set()
    for a, b, phase in _runs(_labels(traj)[idx]):
        if phase in PHASE_SHADING and t[idx[b]] > t[idx[a]]:
            ax.axvspan(t[idx[a]], t[idx[b]], zorder=0, gid=f"shade_{phase}", **PHASE_SHADING[phase])
            shown.add(phase)
    return shown


@_styled
def fig_timeseries(traj: Trajectory, *, window: tuple[float, float] | None = None) -> Figure:
    """Time series: CoM height, theta, phi, the wall's forces and the motor torque.

    ``window`` defaults to the last two whole cycles; ``(traj.t[0], traj.t[-1])`` shows
    the run.  Flight is shaded grey and two-point / wedged contact hatched
    (:data:`PHASE_SHADING`); impacts are dotted vertical lines (gid ``impacts``).  Axes
    labels and curve gids: ``height`` (``com_y``), ``theta`` (``theta``), ``phi``
    (``phi``), ``forces`` (``normal_force``: sum over corners of |F_x|,
    ``tangential_force``: sum of F_y), ``torque`` (``tau``, impulses excluded).
    """
    _require_samples(traj)
    window = window or cycle_window(traj, 2)
    idx = _window_indices(traj, window)
    t = traj.t[idx]
    fig = Figure(figsize=(8.0, 9.0), layout="constrained")
    axes = fig.subplots(5, 1, sharex=True)
    names = ("height", "theta", "phi", "forces", "torque")
    shown: set[str] = set()
    for ax, name in zip(axes, names):
        ax.set_label(name)
        shown |= _shade_phases(ax, traj, idx)
        for e in traj.events:
            if e.kind == "impact" and window[0] <= e.t <= window[1]:
                ax.axvline(e.t, color="black", linewidth=0.7, linestyle=(0, (1.0, 2.0)),
                           gid="impacts", zorder=1)
        ax.grid(True)
    com = traj.com()[idx]
    axes[0].plot(t, com[:, 1], color="black", gid="com_y")
    axes[0].set_ylabel("CoM y (m)")
    axes[1].plot(t, traj.q[idx, 2], color="black", gid="theta")
    axes[1].set_ylabel(r"$\theta$ (rad)")
    axes[2].plot(t, traj.q[idx, 3], color="black", gid="phi")
    axes[2].set_ylabel(r"$\varphi$ (rad)")
    F = traj.forces[idx]
    axes[3].plot(t, np.abs(F[..., 0]).sum(axis=1), color="black", gid="normal_force",
                 label=r"normal $\Sigma|F_x|$")
    axes[3].plot(t, F[..., 1].sum(axis=1), color="black", linestyle=(0, (4.0, 2.0)),
                 gid="tangential_force", label=r"tangential $\Sigma F_y$")
    axes[3].set_ylabel("wall force (N)")
    axes[3].legend(loc="upper right", ncols=2)
    tau = np.where(np.isfinite(traj.tau[idx]), traj.tau[idx], np.nan)
    axes[4].plot(t, tau, color="black", gid="tau")
    axes[4].set_ylabel(r"motor torque $\tau$ (N m)")
    axes[4].set_xlabel("t (s)")
    axes[4].set_xlim(t[0], t[-1])
    handles = [Patch(label=ph, **PHASE_SHADING[ph]) for ph in PHASE_SHADING if ph in shown]
    handles.append(Patch(facecolor="white", edgecolor="0.6", label="stance"))
    handles.append(Line2D([], [], color="black", linewidth=0.7, linestyle=(0, (1.0, 2.0)),
                          label="impact"))
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles))
    fig.suptitle(f"{traj.params.name}: t = {window[0]:.3f} .. {window[1]:.3f} s", fontsize=9.5)
    return fig


# -- all of them --------------------------------------------------------------------------------

def paper_figures(traj: Trajectory, two_point: Trajectory | None = None) -> dict[str, Figure]:
    """Every figure of this module for ``traj`` (Fig. 3 only when ``two_point`` is given).

    Keys (file stems): ``fig3_gaits``, ``fig5_phase``, ``fig6_phases``, ``fig7_com``,
    ``fig9_filmstrip``, ``timeseries``.
    """
    figs: dict[str, Figure] = {}
    if two_point is not None:
        figs["fig3_gaits"] = fig3_gaits(traj, two_point)
    figs["fig5_phase"] = fig5_phase(traj)
    figs["fig6_phases"] = fig6_phases(traj)
    figs["fig7_com"] = fig7_com(traj)
    figs["fig9_filmstrip"] = fig9_filmstrip(traj)
    figs["timeseries"] = fig_timeseries(traj)
    return figs


def write_figures(figs: dict[str, Figure], out: str | Path, formats: Iterable[str] = _FORMATS,
                  *, dpi: int = 150) -> list[Path]:
    """Save each figure as ``out/<name>.<format>`` for every format; returns the paths."""
    out = Path(out)
    paths = []
    for name, fig in figs.items():
        for fmt in formats:
            with matplotlib.rc_context(STYLE):
                paths.append(save_figure(fig, out / f"{name}.{fmt}", dpi=dpi))
    return paths
