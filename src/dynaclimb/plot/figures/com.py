"""Fig. 7: the CoM during two leaps beside the closed-form parabola of eqs. (4)-(8)."""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.figure import Figure

from dynaclimb.model import analytic
from dynaclimb.analysis import metrics
from dynaclimb.model import kinematics as model
from dynaclimb.params import ParameterError
from dynaclimb.trajectory import Trajectory
from dynaclimb.plot.samples import require_samples, window_indices
from dynaclimb.plot.scenery import draw_scenery, wall_extent
from dynaclimb.plot.style import styled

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


@styled
def fig7_com(traj: Trajectory, *, leaps: int = 2, window: tuple[float, float] | None = None) -> Figure:
    """Fig. 7: the CoM during ``leaps`` leaps, full simulation beside the closed form.

    The full model's CoM (gid ``com_full``) over the last ``leaps`` leaps (or ``window``),
    and for each lift-off in it the closed-form parabola of eqs. (4), (5), (6) over eq.
    (8)'s flight time, launched from the simulated lift-off CoM (gid
    ``com_closed_form``, :func:`closed_form_leaps`).  Lift-offs (gid ``liftoff``) and
    impacts (gid ``impact``) are marked.  The walls x = -d/2, +d/2 are vertical lines
    (gid ``walls``); an environment's walls and pegs are drawn by
    :func:`dynaclimb.plot.scenery.draw_scenery` over the heights shown.  Axes label ``com``.
    """
    require_samples(traj)
    if window is None:
        rows = metrics.leap_table(traj)
        if rows.empty:
            raise ValueError("the trajectory has no completed leap to show")
        window = (float(rows["t_start"].iloc[max(len(rows) - leaps, 0)]),
                  float(rows["t_end"].iloc[-1]))
    idx = window_indices(traj, window)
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
    if traj.params.environment is None:
        ax.axvline(-d / 2, color="black", linewidth=1.6, gid="walls")
        ax.axvline(d / 2, color="black", linewidth=1.6)
        ax.set_xlim(-d / 2 - 0.05 * d, d / 2 + 0.05 * d)
    else:  # the walls and pegs beside the CoM's heights (the y-range the curves gave)
        y_lo, y_hi = ax.get_ylim()
        x_lo, x_hi = wall_extent(traj.params, y_lo, y_hi)
        out = 0.05 * (x_hi - x_lo)
        draw_scenery(ax, traj.params, y_lo, y_hi, width=out)
        ax.set_xlim(x_lo - out, x_hi + out)
        ax.set_ylim(y_lo, y_hi)
    ax.grid(True)
    ax.set_xlabel("CoM x (m)")
    ax.set_ylabel("CoM y (m)")
    note = "" if parabolas else " (eq. 10 has no solution: no closed form)"
    ax.set_title(f"{traj.params.name}: the CoM during {leaps} leaps{note}")
    ax.legend(loc="best")
    return fig
