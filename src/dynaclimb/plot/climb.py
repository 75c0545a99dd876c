"""The climb of one run in the paper's Fig. 3 style: the channel, the body traced, the CoM height.

:func:`plot_climb` takes a :class:`~dynaclimb.trajectory.Trajectory` (it never runs a
simulation) and returns a :class:`matplotlib.figure.Figure`, built without ``pyplot``
(headless, no global figure registry, the caller's backend untouched).

Artists carry a ``gid`` so that tests and scripts can find what the figure shows:

===================  =====================================================================
gid                  artist
===================  =====================================================================
``walls``            the two channel walls (x = -d/2, +d/2, or the environment's
                     polylines, :mod:`dynaclimb.plot.scenery`), left panel
``pegs``             the environment's pegs, if any, left panel
``body_outlines``    the main body's rectangle every ``trace_every`` seconds, left panel
``com_path``         the CoM path (x, y) at every sample, left panel
``impact_corners``   the impacting corner at each impact, left panel
``com_height``       the CoM height vs time at every sample, right panel
``impacts``          the CoM height at each impact event, right panel
``flight``           shading of the flight intervals, right panel
``multi_contact``    hatching of the two-point and wedged intervals, right panel
===================  =====================================================================

The two axes are labelled ``"climb"`` (left) and ``"height"`` (right) via
``Axes.get_label()``.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from dynaclimb.model import kinematics as model
from dynaclimb.plot.robot import body_outline
from dynaclimb.plot.scenery import draw_scenery, wall_extent
from dynaclimb.plot.samples import phase_labels, require_samples, runs
from dynaclimb.trajectory import EventLog, Trajectory

__all__ = ["plot_climb"]

_WALL_WIDTH = 0.18
"""Hatched solid drawn beyond each wall, as a fraction of the channel width d (of the
walls' x-extent over the panel's heights, with an environment)."""


def _trace_indices(t: np.ndarray, trace_every: float) -> np.ndarray:
    """Sample indices nearest to t0, t0 + trace_every, ..., plus the last sample."""
    times = np.arange(t[0], t[-1] + 0.5 * trace_every, trace_every)
    times = times[times <= t[-1] + 1e-12]
    idx = np.clip(np.searchsorted(t, times, side="left"), 0, len(t) - 1)
    # nearest, not just the next one
    prev = np.clip(idx - 1, 0, len(t) - 1)
    use_prev = np.abs(t[prev] - times) < np.abs(t[idx] - times)
    idx = np.where(use_prev, prev, idx)
    return np.unique(np.append(idx, len(t) - 1))


def _channel_panel(ax, traj: Trajectory, com: np.ndarray, trace_every: float) -> None:
    """Left: channel, body outlines every ``trace_every`` s, CoM path, impacting corners."""
    p = traj.params
    robot, d = p.robot, p.channel.d
    idx = _trace_indices(np.asarray(traj.t, dtype=float), trace_every)
    outlines = np.array([body_outline(traj.q[i], robot) for i in idx])
    shade = np.linspace(0.78, 0.45, len(idx)) if len(idx) > 1 else np.array([0.6])
    ax.add_collection(LineCollection(list(outlines), colors=[str(s) for s in shade], linewidths=0.7,
                                     gid="body_outlines", label=f"body every {trace_every * 1e3:.3g} ms",
                                     zorder=2))
    all_pts = np.concatenate([outlines.reshape(-1, 2), com])
    y_lo, y_hi = float(all_pts[:, 1].min()), float(all_pts[:, 1].max())
    x_lo, x_hi = wall_extent(p, y_lo, y_hi)
    scale = x_hi - x_lo  # d without an environment
    pad = 0.05 * max(y_hi - y_lo, scale)
    y_lo, y_hi = y_lo - pad, y_hi + pad
    x_lo, x_hi = wall_extent(p, y_lo, y_hi)
    x_out = _WALL_WIDTH * scale
    draw_scenery(ax, p, y_lo, y_hi, width=x_out, label="walls")
    ax.plot(com[:, 0], com[:, 1], color="black", linewidth=1.2, gid="com_path",
            label="CoM path", zorder=4)
    pts = [model.corner_positions(np.asarray(e.q_after), robot)[model.CORNERS.index(e.corner)]
           for e in traj.events if e.kind == "impact" and e.corner in model.CORNERS]
    if pts:
        pts = np.array(pts)
        ax.plot(pts[:, 0], pts[:, 1], linestyle="none", marker="o", markersize=4,
                markerfacecolor="white", markeredgecolor="black", gid="impact_corners",
                label="impacting corner", zorder=5)
    ax.set_xlim(x_lo - x_out, x_hi + x_out)
    ax.set_ylim(y_lo, y_hi)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    where = (f"channel d = {d * 1e3:.3g} mm" if p.environment is None
             else f"environment {p.environment.name}")
    ax.set_title(f"{p.name}: {where}", fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=8, frameon=False)


def _height_panel(ax, traj: Trajectory, com: np.ndarray, period: float) -> None:
    """Right: CoM height vs time, impacts marked, flight shaded, multi-contact hatched."""
    t = np.asarray(traj.t, dtype=float)
    robot = traj.params.robot
    shaded = set()
    for a, b, phase in runs(phase_labels(traj)):
        if t[b] <= t[a] or phase == "stance":
            continue
        if phase == "flight":
            ax.axvspan(t[a], t[b], facecolor="0.88", edgecolor="none", zorder=0, gid="flight")
        else:  # two-point or wedged
            ax.axvspan(t[a], t[b], facecolor="none", edgecolor="0.55", hatch="xx",
                       linewidth=0.0, zorder=0, gid="multi_contact")
        shaded.add("flight" if phase == "flight" else "multi")
    ax.plot(t, com[:, 1], color="black", linewidth=1.2, gid="com_height", label="CoM height",
            zorder=3)
    # the impacts the samples cover: all of them, or those of the last leaps a long run kept
    log = EventLog.of(traj.events)
    inside = np.flatnonzero(log.kind_is("impact") & (log.t >= t[0]) & (log.t <= t[-1]))
    impacts = [log[k] for k in inside.tolist()]
    if impacts:
        ax.plot([e.t for e in impacts], [model.com(np.asarray(e.q_after), robot)[1] for e in impacts],
                linestyle="none", marker="v", markersize=6, markerfacecolor="white",
                markeredgecolor="black", gid="impacts", label="impact", zorder=4)
    handles, _ = ax.get_legend_handles_labels()
    if "flight" in shaded:
        handles.append(Patch(facecolor="0.88", edgecolor="none", label="flight"))
    handles.append(Patch(facecolor="white", edgecolor="0.6", label="stance"))
    if "multi" in shaded:
        handles.append(Patch(facecolor="white", edgecolor="0.55", hatch="xx",
                             label="two-point / wedged"))
    ax.legend(handles=handles, loc="upper left", fontsize=8)
    ax.set_xlim(t[0], t[-1] if t[-1] > t[0] else t[0] + period)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("CoM height y (m)")
    ax.grid(True, color="0.85", linewidth=0.5)
    leaps = traj.stats.get("leaps", "?")
    if "recorded_leaps" in traj.stats:
        leaps = f"the last {traj.stats['recorded_leaps']} of {leaps}"
    ax.set_title(f"{len(impacts)} impacts, {leaps} leaps; status: {traj.status.value}", fontsize=10)


def plot_climb(traj: Trajectory, *, trace_every: float | None = None) -> Figure:
    """The climb in the paper's Fig. 3 style.

    Left: the channel walls, the main body's rectangle traced every ``trace_every``
    seconds (default: one eighth of the forcing period, i.e. four outlines per leap of
    the period-1 gait; light to dark grey as time goes on), the CoM path and the
    impacting corners.  Equal aspect, metres.
    Right: CoM height vs time (s, m) with the impacts marked and the flight intervals
    shaded (two-point or wedged contact, if any, hatched).

    Raises ``ValueError`` for a trajectory without samples (``record=False``) or a
    non-positive ``trace_every``.
    """
    require_samples(traj)
    period = 2 * math.pi / traj.params.drive.omega
    if trace_every is None:
        trace_every = period / 8
    if not (math.isfinite(trace_every) and trace_every > 0):
        raise ValueError(f"trace_every = {trace_every!r} must be a positive number of seconds")
    com = traj.com()
    fig = Figure(figsize=(10.0, 6.0), layout="constrained")
    gs = fig.add_gridspec(1, 2, width_ratios=[1.0, 1.8])
    _channel_panel(fig.add_subplot(gs[0, 0], label="climb"), traj, com, trace_every)
    _height_panel(fig.add_subplot(gs[0, 1], label="height"), traj, com, period)
    return fig
