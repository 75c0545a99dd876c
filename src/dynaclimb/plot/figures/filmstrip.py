"""Fig. 9 style: a filmstrip of one cycle and the configuration after nine cycles."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator

from dynaclimb.analysis import metrics
from dynaclimb.trajectory import Trajectory
from dynaclimb.plot.robot import RobotArtist, robot_extent
from dynaclimb.plot.scenery import draw_scenery, wall_extent
from dynaclimb.plot.samples import interpolate, leaps_per_cycle, require_samples
from dynaclimb.plot.style import styled

# -- Fig. 9 -------------------------------------------------------------------------------------

def _frame_panel(ax, traj: Trajectory, q: np.ndarray, xlim, ylim, title: str, show_y: bool) -> None:
    p = traj.params
    d = p.channel.d
    if p.environment is None:
        draw_scenery(ax, p, ylim[0], ylim[1], width=xlim[1] - d / 2)
    else:  # the solid filled out past both axis edges
        draw_scenery(ax, p, ylim[0], ylim[1], width=xlim[1] - xlim[0])
    RobotArtist(ax, p.robot, q)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal", adjustable="box")
    ax.set_title(title, fontsize=7.5)
    if p.environment is None:
        ax.set_xticks([-d / 2, 0.0, d / 2])
    else:
        ax.xaxis.set_major_locator(MaxNLocator(nbins=3))
    ax.tick_params(labelsize=6.5)
    ax.set_xlabel("x (m)", fontsize=7)
    if show_y:
        ax.set_ylabel("y (m)", fontsize=7)
    else:
        ax.tick_params(labelleft=False)


@styled
def fig9_filmstrip(traj: Trajectory, *, frames: int = 8, cycles: int = 9) -> Figure:
    """Fig. 9 style: one full cycle in ``frames`` frames (top row), and the configuration
    at the end of each of ``cycles`` consecutive cycles (bottom row).

    The cycles are the last ``cycles`` whole cycles of the run (fewer if it has fewer);
    the top row shows the first of them.  Each row shares one height scale, so the climb
    shows.  Axes labels ``cycle-k`` (top) and ``end-k`` (bottom); robot gids as in
    :class:`RobotArtist`.  Frame times are written in the panel titles.
    """
    require_samples(traj)
    rows = metrics.leap_table(traj)
    if rows.empty:
        raise ValueError("the trajectory has no completed leap to show")
    m = leaps_per_cycle(traj)
    n_cycles = max(min(cycles, len(rows) // m), 1)
    first = len(rows) - n_cycles * m
    starts = [float(rows["t_start"].iloc[first + k * m]) for k in range(n_cycles)]
    ends = [float(rows["t_end"].iloc[first + k * m + m - 1]) for k in range(n_cycles)]
    film_t = np.linspace(starts[0], ends[0], frames, endpoint=False)
    q_film, _ = interpolate(traj, film_t)
    q_end, _ = interpolate(traj, np.array(ends) - 1e-9)  # the state just before the cycle's impact
    robot, d = traj.params.robot, traj.params.channel.d
    ext = np.array([robot_extent(qi, robot) for qi in np.vstack([q_film, q_end])])
    ncols = max(frames, n_cycles)

    def ylim_of(e):
        lo, hi = float(e[:, 2].min()), float(e[:, 3].max())
        pad = 0.05 * (hi - lo)
        return lo - pad, hi + pad

    yl_film = ylim_of(ext[:frames])
    yl_end = ylim_of(ext[frames:])
    if traj.params.environment is None:
        half_w = max(float(np.max(np.abs(ext[:, :2]))), d / 2) * 1.05
        x_mid = 0.0
    else:  # every panel the same x-range: the robot and the walls of both rows
        spans = [wall_extent(traj.params, *yl) for yl in (yl_film, yl_end)]
        lo = min(float(ext[:, 0].min()), *(s[0] for s in spans))
        hi = max(float(ext[:, 1].max()), *(s[1] for s in spans))
        x_mid, half_w = 0.5 * (lo + hi), 0.5 * (hi - lo) * 1.05
    xlim = (x_mid - half_w, x_mid + half_w)
    panel_w = 1.2
    heights = [panel_w * (yl[1] - yl[0]) / (2 * half_w) for yl in (yl_film, yl_end)]
    fig = Figure(figsize=(panel_w * ncols + 0.6, sum(heights) + 2.0), layout="constrained")
    grid = fig.add_gridspec(2, ncols, height_ratios=heights)
    for k in range(frames):
        ax = fig.add_subplot(grid[0, k], label=f"cycle-{k}")
        _frame_panel(ax, traj, q_film[k], xlim, yl_film,
                     f"{(film_t[k] - film_t[0]) * 1e3:.1f} ms", k == 0)
    for k in range(n_cycles):
        ax = fig.add_subplot(grid[1, k], label=f"end-{k}")
        _frame_panel(ax, traj, q_end[k], xlim, yl_end,
                     f"end of cycle {k + 1}\nt = {ends[k]:.3f} s", k == 0)
    period_ms = (ends[0] - starts[0]) * 1e3
    fig.suptitle(f"{traj.params.name}: top, one cycle ({period_ms:.1f} ms, {m} leaps) from "
                 f"t = {starts[0]:.3f} s; bottom, the end of {n_cycles} consecutive cycles",
                 fontsize=9.5)
    return fig
