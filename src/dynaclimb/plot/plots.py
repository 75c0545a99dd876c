"""Figures of a simulated climb (the paper's Fig. 3 style); plotting only, no physics.

Every function takes a :class:`~dynaclimb.trajectory.Trajectory` (it never runs a
simulation) and returns a :class:`matplotlib.figure.Figure`.  Figures are built with
``matplotlib.figure.Figure`` directly, never through ``pyplot``, so this module works
headless (no display, no GUI backend, no global figure registry) and never changes
the caller's matplotlib backend.  The physics modules never import this one.

Artists carry a ``gid`` so that tests and scripts can find what a figure shows:

===================  =====================================================================
gid                  artist
===================  =====================================================================
``walls``            the two channel walls (x = -d/2, +d/2), left panel
``body_outlines``    the main body's rectangle every ``trace_every`` seconds, left panel
``com_path``         the CoM path (x, y) at every sample, left panel
``impact_corners``   the impacting corner at each impact, left panel
``com_height``       the CoM height vs time at every sample, right panel
``impacts``          the CoM height at each impact event, right panel
``flight``           shading of the flight intervals, right panel
===================  =====================================================================

The two axes are labelled ``"climb"`` (left) and ``"height"`` (right) via
``Axes.get_label()``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.patches import Patch

from dynaclimb.model import kinematics as model
from dynaclimb.trajectory import EventLog, Trajectory

__all__ = ["plot_climb", "plot_stability_map", "save_figure", "RECTANGLE_ORDER"]

RECTANGLE_ORDER: tuple[int, ...] = tuple(
    model.CORNERS.index(name) for name in ("bottom-left", "bottom-right", "top-right", "top-left"))
"""Indices into :data:`dynaclimb.model.kinematics.CORNERS` that walk the body's rectangle around."""

_FLIGHT = "flight"
_VECTOR_SUFFIXES = {".svg", ".pdf", ".eps", ".ps"}
_RASTER_SUFFIXES = {".png", ".jpg", ".jpeg", ".tif", ".tiff", ".webp"}


def _require_samples(traj: Trajectory) -> None:
    if len(traj.t) == 0:
        raise ValueError(
            "the trajectory has no samples (it was simulated with record=False); "
            "simulate with record=True to plot it")


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) sample indices of each run of True in ``mask``."""
    if mask.size == 0:
        return []
    m = np.concatenate([[False], mask.astype(bool), [False]])
    d = np.diff(m.astype(int))
    starts = np.flatnonzero(d == 1)
    ends = np.flatnonzero(d == -1) - 1
    return list(zip(starts.tolist(), ends.tolist()))


def _trace_indices(t: np.ndarray, trace_every: float) -> np.ndarray:
    """Sample indices nearest to t0, t0 + trace_every, ..., plus the last sample."""
    times = np.arange(t[0], t[-1] + 0.5 * trace_every, trace_every)
    times = times[times <= t[-1] + 1e-12]
    idx = np.clip(np.searchsorted(t, times, side="left"), 0, len(t) - 1)
    # nearest, not just the next one
    prev = np.clip(idx - 1, 0, len(t) - 1)
    use_prev = np.abs(t[prev] - times) < np.abs(t[idx] - times)
    idx = np.where(use_prev, prev, idx)
    idx = np.unique(np.append(idx, len(t) - 1))
    return idx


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
    _require_samples(traj)
    p = traj.params
    robot = p.robot
    d = p.channel.d
    period = 2 * math.pi / p.drive.omega
    if trace_every is None:
        trace_every = period / 8
    if not (math.isfinite(trace_every) and trace_every > 0):
        raise ValueError(f"trace_every = {trace_every!r} must be a positive number of seconds")

    t = np.asarray(traj.t, dtype=float)
    q = np.asarray(traj.q, dtype=float)
    com = model.com_rows(q, robot)
    # the impacts the samples cover: all of them, or those of the last leaps a long run kept
    log = EventLog.of(traj.events)
    inside = np.flatnonzero(log.kind_is("impact") & (log.t >= t[0]) & (log.t <= t[-1]))
    impacts = [log[k] for k in inside.tolist()]
    impact_t = np.array([e.t for e in impacts], dtype=float)
    impact_y = np.array([model.com(np.asarray(e.q_after), robot)[1] for e in impacts], dtype=float)

    fig = Figure(figsize=(10.0, 6.0), layout="constrained")
    gs = fig.add_gridspec(1, 2, width_ratios=[1.0, 1.8])
    ax = fig.add_subplot(gs[0, 0], label="climb")
    ah = fig.add_subplot(gs[0, 1], label="height")

    # -- left: channel, body outlines, CoM path ----------------------------------------
    idx = _trace_indices(t, trace_every)
    corners = np.array([model.corner_positions(q[i], robot)[list(RECTANGLE_ORDER)] for i in idx])
    outlines = np.concatenate([corners, corners[:, :1]], axis=1)  # closed rectangles
    shade = np.linspace(0.78, 0.45, len(idx)) if len(idx) > 1 else np.array([0.6])
    body = LineCollection(list(outlines), colors=[str(s) for s in shade], linewidths=0.7,
                          gid="body_outlines", label=f"body every {trace_every * 1e3:.3g} ms",
                          zorder=2)
    ax.add_collection(body)

    all_pts = np.concatenate([outlines.reshape(-1, 2), com])
    y_lo, y_hi = float(all_pts[:, 1].min()), float(all_pts[:, 1].max())
    pad = 0.05 * max(y_hi - y_lo, d)
    y_lo, y_hi = y_lo - pad, y_hi + pad
    x_out = 0.18 * d
    for sgn in (-1.0, 1.0):
        inner, outer = sgn * d / 2, sgn * (d / 2 + x_out)
        ax.fill_betweenx([y_lo, y_hi], inner, outer, facecolor="0.9", edgecolor="0.6",
                         hatch="////", linewidth=0.0, zorder=0)
    ax.vlines([-d / 2, d / 2], y_lo, y_hi, colors="black", linewidths=2.0, gid="walls",
              label="walls", zorder=3)
    ax.plot(com[:, 0], com[:, 1], color="black", linewidth=1.2, gid="com_path",
            label="CoM path", zorder=4)
    if impacts:
        pts = []
        for e in impacts:
            if e.corner in model.CORNERS:
                pts.append(model.corner_positions(np.asarray(e.q_after), robot)[
                    model.CORNERS.index(e.corner)])
        if pts:
            pts = np.array(pts)
            ax.plot(pts[:, 0], pts[:, 1], linestyle="none", marker="o", markersize=4,
                    markerfacecolor="white", markeredgecolor="black", gid="impact_corners",
                    label="impacting corner", zorder=5)
    ax.set_xlim(-d / 2 - x_out, d / 2 + x_out)
    ax.set_ylim(y_lo, y_hi)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{p.name}: channel d = {d * 1e3:.3g} mm", fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=8, frameon=False)

    # -- right: CoM height vs time ------------------------------------------------------
    modes = list(traj.modes)
    mode = np.asarray(traj.mode, dtype=int)
    labels = np.array([modes[m] if 0 <= m < len(modes) else "" for m in mode], dtype=object)
    flight = labels == _FLIGHT
    multi = np.array([lab.startswith(("two-point", "wedged")) for lab in labels], dtype=bool)
    first = True
    for i0, i1 in _runs(flight):
        if t[i1] > t[i0]:
            ah.axvspan(t[i0], t[i1], facecolor="0.88", edgecolor="none", zorder=0, gid="flight")
            first = False
    shaded_multi = False
    for i0, i1 in _runs(multi):
        if t[i1] > t[i0]:
            ah.axvspan(t[i0], t[i1], facecolor="none", edgecolor="0.55", hatch="xx",
                       linewidth=0.0, zorder=0, gid="multi_contact")
            shaded_multi = True
    ah.plot(t, com[:, 1], color="black", linewidth=1.2, gid="com_height", label="CoM height",
            zorder=3)
    if impacts:
        ah.plot(impact_t, impact_y, linestyle="none", marker="v", markersize=6,
                markerfacecolor="white", markeredgecolor="black", gid="impacts",
                label="impact", zorder=4)
    handles, _ = ah.get_legend_handles_labels()
    if not first:
        handles.append(Patch(facecolor="0.88", edgecolor="none", label="flight"))
    handles.append(Patch(facecolor="white", edgecolor="0.6", label="stance"))
    if shaded_multi:
        handles.append(Patch(facecolor="white", edgecolor="0.55", hatch="xx",
                             label="two-point / wedged"))
    ah.legend(handles=handles, loc="upper left", fontsize=8)
    ah.set_xlim(t[0], t[-1] if t[-1] > t[0] else t[0] + period)
    ah.set_xlabel("t (s)")
    ah.set_ylabel("CoM height y (m)")
    ah.grid(True, color="0.85", linewidth=0.5)
    leaps = traj.stats.get("leaps", "?")
    if "recorded_leaps" in traj.stats:
        leaps = f"the last {traj.stats['recorded_leaps']} of {leaps}"
    ah.set_title(f"{len(impacts)} impacts, {leaps} leaps; status: {traj.status.value}", fontsize=10)
    return fig


def save_figure(fig: Figure, path: str | Path, *, dpi: int = 150) -> Path:
    """Write ``fig`` to ``path``; the suffix picks the format (png at ``dpi``; svg, pdf vector).

    Missing parent directories are created.  Returns the path written.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in _VECTOR_SUFFIXES | _RASTER_SUFFIXES:
        raise ValueError(f"unknown figure format {path.suffix!r} of {str(path)!r}; allowed: "
                         f"{', '.join(sorted(_RASTER_SUFFIXES | _VECTOR_SUFFIXES))}")
    path.parent.mkdir(parents=True, exist_ok=True)
    kwargs = {"dpi": dpi} if suffix in _RASTER_SUFFIXES else {}
    fig.savefig(path, format=suffix[1:], **kwargs)
    return path


def plot_stability_map(ds, metric: str = "dy_leap") -> Figure:
    """A stability map (from :func:`dynaclimb.sweep.stability.stability_map`) of one metric.

    The metric is drawn in grey levels over the two swept parameters; designs that do not
    climb periodically are left white and labelled by their gait; the stable region
    (a periodic climbing gait with max |multiplier| < 1) is outlined in black.
    """
    x_name, y_name = ds.attrs["x"], ds.attrs["y"]
    xs, ys = ds[x_name].values, ds[y_name].values
    values = ds[metric].values.astype(float)
    fig = Figure(figsize=(7.5, 5.5), layout="constrained")
    ax = fig.add_subplot()
    scale = 1e3 if ds[metric].attrs.get("units") == "m" else 1.0
    unit = "mm" if scale == 1e3 else ds[metric].attrs.get("units", "")
    mesh = ax.pcolormesh(xs, ys, values * scale, cmap="Greys", shading="nearest", gid="metric")
    fig.colorbar(mesh, ax=ax, label=f"{metric} ({unit})")
    segments = _region_outline(xs, ys, ds["stable"].values.astype(bool))
    ax.add_collection(LineCollection(segments, colors="black", linewidths=2.0, gid="stable_outline"))
    ax.plot([], [], color="black", linewidth=2.0, label="stable region (max |multiplier| < 1)")
    short = {"falling": "F", "jammed": "J", "chattering": "C", "irregular": "?", "error": "E"}
    gaits = ds["gait"].values
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            g = str(gaits[i, j])
            mark = short.get(g) or ("D" if g.endswith("descending") else
                                    (g.split()[0].replace("period-", "P") if g.startswith("period-")
                                     and not g.startswith("period-1 ") else ""))
            if mark:
                ax.text(x, y, mark, ha="center", va="center", fontsize=7, color="black",
                        bbox=dict(boxstyle="round,pad=0.1", fc="white", ec="none", alpha=0.7))
    ax.set_xlabel(f"{x_name} ({ds[x_name].attrs.get('units', '')})")
    ax.set_ylabel(f"{y_name} ({ds[y_name].attrs.get('units', '')})")
    ax.set_title(f"{ds.attrs.get('base', '')}: {metric}; F fell, D descends, Pn period-n, "
                 "? irregular", fontsize=9)
    fig.legend(loc="outside lower center", fontsize=8)
    return fig


def _edges(c: np.ndarray) -> np.ndarray:
    """Cell edges around grid coordinates (midpoints, extended at the ends)."""
    if len(c) == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[c[0] - (mid[0] - c[0])], mid, [c[-1] + (c[-1] - mid[-1])]])


def _region_outline(xs: np.ndarray, ys: np.ndarray, inside: np.ndarray) -> list:
    """Segments along the cell edges that separate ``inside`` cells from the others."""
    ex, ey = _edges(np.asarray(xs, float)), _edges(np.asarray(ys, float))
    padded = np.pad(inside, 1, constant_values=False)
    segs = []
    ny, nx = inside.shape
    for i in range(ny):
        for j in range(nx):
            if not inside[i, j]:
                continue
            if not padded[i, j + 1]:      # below
                segs.append([(ex[j], ey[i]), (ex[j + 1], ey[i])])
            if not padded[i + 1, j + 2]:  # right
                segs.append([(ex[j + 1], ey[i]), (ex[j + 1], ey[i + 1])])
            if not padded[i + 2, j + 1]:  # above
                segs.append([(ex[j], ey[i + 1]), (ex[j + 1], ey[i + 1])])
            if not padded[i + 1, j]:      # left
                segs.append([(ex[j], ey[i]), (ex[j], ey[i + 1])])
    return segs
