"""Time series: height, theta, phi, wall forces and motor torque, phases shaded."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from dynaclimb.trajectory import Trajectory
from dynaclimb.plot.samples import cycle_window, phase_labels, require_samples, runs, window_indices
from dynaclimb.plot.style import PHASE_SHADING, styled

# -- time series --------------------------------------------------------------------------------

def _shade_phases(ax, traj: Trajectory, idx: np.ndarray) -> set[str]:
    t = traj.t
    shown = set()
    for a, b, phase in runs(phase_labels(traj)[idx]):
        if phase in PHASE_SHADING and t[idx[b]] > t[idx[a]]:
            ax.axvspan(t[idx[a]], t[idx[b]], zorder=0, gid=f"shade_{phase}", **PHASE_SHADING[phase])
            shown.add(phase)
    return shown


@styled
def fig_timeseries(traj: Trajectory, *, window: tuple[float, float] | None = None) -> Figure:
    """Time series: CoM height, theta, phi, the wall's forces and the motor torque.

    ``window`` defaults to the last two whole cycles; ``(traj.t[0], traj.t[-1])`` shows
    the run.  Flight is shaded grey and two-point / wedged contact hatched
    (:data:`PHASE_SHADING`); impacts are dotted vertical lines (gid ``impacts``).  Axes
    labels and curve gids: ``height`` (``com_y``), ``theta`` (``theta``), ``phi``
    (``phi``), ``forces`` (``normal_force``: sum over corners of |F_x|,
    ``tangential_force``: sum of F_y), ``torque`` (``tau``, impulses excluded).
    """
    require_samples(traj)
    window = window or cycle_window(traj, 2)
    idx = window_indices(traj, window)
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
