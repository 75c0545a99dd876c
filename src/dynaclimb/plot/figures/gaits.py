"""Fig. 3 style: the main body traced over time, single and double support."""

from __future__ import annotations

import math

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from dynaclimb.trajectory import Trajectory
from dynaclimb.plot.robot import body_outline
from dynaclimb.plot.scenery import draw_scenery, wall_extent
from dynaclimb.plot.samples import cycle_window, interpolate, phase_labels, require_samples, window_indices
from dynaclimb.plot.style import styled

# -- Fig. 3 -------------------------------------------------------------------------------------

def _gait_name(traj: Trajectory, idx: np.ndarray) -> str:
    phases = set(phase_labels(traj)[idx])
    if "two-point" in phases:
        return "double support (two-point)"
    if "wedged" in phases:
        return "wedged between the walls"
    return "single support (purely dynamic)"


def _trace_panel(ax, traj: Trajectory, window: tuple[float, float], every: float, title: str) -> None:
    p = traj.params
    robot = p.robot
    idx = window_indices(traj, window)
    t = traj.t[idx]
    times = np.arange(t[0], t[-1] + 1e-12, every)
    q_at, _ = interpolate(traj, times)
    outlines = np.array([body_outline(qi, robot) for qi in q_at])
    shade = np.linspace(0.75, 0.0, len(times)) if len(times) > 1 else np.array([0.0])
    ax.add_collection(LineCollection(list(outlines), colors=[str(s) for s in shade],
                                     linewidths=0.6, gid="body_outlines", zorder=2))
    com = traj.com()[idx]
    ax.plot(com[:, 0], com[:, 1], color="black", linewidth=1.0, linestyle=(0, (4.0, 2.0)),
            gid="com_path", zorder=4)
    pts = np.concatenate([outlines.reshape(-1, 2), com])
    y_lo, y_hi = float(pts[:, 1].min()), float(pts[:, 1].max())
    x_lo, x_hi = wall_extent(p, y_lo, y_hi)
    scale = x_hi - x_lo  # d without an environment
    pad = 0.04 * max(y_hi - y_lo, scale)
    x_lo, x_hi = wall_extent(p, y_lo - pad, y_hi + pad)
    draw_scenery(ax, p, y_lo - pad, y_hi + pad, width=0.15 * scale)
    ax.set_xlim(x_lo - 0.15 * scale, x_hi + 0.15 * scale)
    ax.set_ylim(y_lo - pad, y_hi + pad)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)


@styled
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
        require_samples(traj)
        ax.set_label(f"fig3{tag}")
        window = cycle_window(traj, cycles)
        every = trace_every or (2 * math.pi / traj.params.drive.omega) / 12
        idx = window_indices(traj, window)
        r, env = traj.params.robot, traj.params.environment
        where = f"d = {traj.params.channel.d:g} m" if env is None else f"environment {env.name}"
        title = (f"({tag}) {traj.params.name}: {_gait_name(traj, idx)}\n"
                 f"W = {r.W:g} m, l_p = {r.l_p:g} m, {where}")
        _trace_panel(ax, traj, window, every, title)
    fig.legend(handles=[Line2D([], [], color="0.4", linewidth=0.6, label="body, light to dark in time"),
                        Line2D([], [], color="black", linestyle=(0, (4.0, 2.0)), label="CoM path")],
               loc="outside lower center", ncols=2)
    return fig
