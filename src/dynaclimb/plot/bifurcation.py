"""The bifurcation diagram: steady landings and continued branches in one figure.

Draws the results of :mod:`dynaclimb.analysis.bifurcation` (it never simulates); built on
``matplotlib.figure.Figure``, no pyplot.
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from dynaclimb.analysis.bifurcation import (
    Bifurcation, Branch, BruteForceResult, ContinuationResult, leading_multiplier)

__all__ = ["plot_bifurcation"]

_MARK = {"period-doubling": ("o", "PD"), "fold": ("s", "fold"),
         "neimark-sacker": ("^", "NS"), "branch-end": ("X", "end")}
_KIND_LABEL = {"period-doubling": "period doubling", "fold": "fold",
               "neimark-sacker": "Neimark-Sacker", "branch-end": "branch ends (border)"}


def plot_bifurcation(result: ContinuationResult | None = None,
                     brute: BruteForceResult | Sequence[BruteForceResult] | None = None, *,
                     title: str | None = None, scale: float = 1.0, unit: str | None = None,
                     annotate: bool = True):
    """Bifurcation diagram: landing angle against the parameter (top), and the leading
    Floquet multiplier of each continued branch (bottom).

    Brute-force landings are grey dots (several results: dots, then crosses); each
    continued branch is a black line through its orbit's landings, solid where the
    orbit is stable and dashed where it is not, thinner for longer periods.  Located
    points are open markers (o period doubling, s fold, ^ Neimark-Sacker, X end of a
    branch at a border) and, with ``annotate``, labelled with their values.  ``scale``
    multiplies parameter values for display (e.g. 1e3 with ``unit="mm"``).  Built with
    ``matplotlib.figure.Figure`` (no pyplot); returns the figure.
    """
    from matplotlib.figure import Figure

    brutes = [] if brute is None else ([brute] if isinstance(brute, BruteForceResult)
                                       else list(brute))
    if result is None and not brutes:
        raise ValueError("plot_bifurcation needs a continuation result or a brute-force result")
    name = result.name if result is not None else brutes[0].name
    base_unit = result.unit if result is not None else brutes[0].unit
    unit = base_unit if unit is None else unit
    xlabel = f"{name} ({unit})" if unit else name
    fig = Figure(figsize=(8.0, 7.5), layout="constrained")
    ax, am = fig.subplots(2, 1, sharex=True, height_ratios=[2.3, 1.0])
    ax.set_label("landings")
    am.set_label("multipliers")
    handles = _draw_brute_force(ax, brutes, scale)
    if result is not None:
        handles += _draw_branches(ax, am, result, scale, annotate)
    ax.set_ylabel("landing angle \u03b8 (rad, mirror-normalised)")
    ax.grid(True, color="0.88", linewidth=0.5)
    ax.legend(handles=handles, fontsize=7, loc="best", framealpha=0.9)
    if title:
        ax.set_title(title, fontsize=10)
    for level in (-1.0, 1.0):
        am.axhline(level, color="0.3", linewidth=0.8, linestyle=":")
    am.set_ylabel("leading multiplier\nsign(Re \u03bb)\u00b7|\u03bb| of DP\u207f", fontsize=8)
    am.set_xlabel(xlabel)
    am.grid(True, color="0.88", linewidth=0.5)
    return fig


def _draw_brute_force(ax, brutes: list[BruteForceResult], scale: float) -> list:
    """The simulated landings of each brute-force result, and a rug where a run failed;
    returns the legend handles."""
    from matplotlib.lines import Line2D

    handles: list = []
    for k, bres in enumerate(brutes):
        marker, size, shade = [(".", 2.5, "0.45"), ("+", 3.0, "0.25")][min(k, 1)]
        xs, ys = [], []
        for i, v in enumerate(bres.values):
            th = bres.theta[i][np.isfinite(bres.theta[i])]
            xs.extend([v * scale] * th.size)
            ys.extend(th.tolist())
        ax.plot(xs, ys, linestyle="none", marker=marker, markersize=size, color=shade,
                gid=f"brute_force_{bres.start}", zorder=2)
        handles.append(Line2D([], [], linestyle="none", marker=marker, color=shade,
                              label=f"simulation, last {bres.theta.shape[1]} landings "
                                    f"({'from rest' if bres.start == 'rest' else 'followed'})"))
        bad = ~bres.ok
        if bad.any():  # a rug along the bottom edge
            ax.plot(bres.values[bad] * scale, np.full(bad.sum(), 0.015), linestyle="none",
                    marker="|", markersize=7, color="black", gid="failed", zorder=2,
                    transform=ax.get_xaxis_transform())
            if k == 0:
                handles.append(Line2D([], [], linestyle="none", marker="|", color="black",
                                      label="simulation failed (fell, jammed, ...)"))
    return handles


def _draw_branches(ax, am, result: ContinuationResult, scale: float, annotate: bool) -> list:
    """Each continued branch's landings (top) and leading multiplier (bottom), and the
    located bifurcations; returns the legend handles."""
    from matplotlib.lines import Line2D

    widths = {1: 2.0, 2: 1.4, 4: 1.0}
    handles: list = []
    for br in result.branches:
        if len(br) == 0:
            continue
        x = br.values * scale
        lw = widths.get(br.period, 0.8)
        for j in range(br.period):
            # no line across a change of landing corner (the angle jumps there)
            cut = np.flatnonzero(np.diff(br.corners[:, j]) != 0) + 1
            for seg in np.split(np.arange(len(br)), cut):
                _segments(ax, x[seg], br.theta[seg, j], br.stable[seg], lw=lw,
                          gid=f"branch-{br.period}")
        lead = np.array([leading_multiplier(m) for m in br.multipliers])
        _segments(am, x, lead, br.stable, lw=lw, gid=f"multiplier-{br.period}")
        am.annotate(f"P{br.period}" if br.period > 1 else "P", (x[-1], lead[-1]),
                    textcoords="offset points", xytext=(3, 0), fontsize=7)
    for b in result.bifurcations:
        marker, short = _MARK[b.kind]
        th = _orbit_theta_at(result.branches[b.branch], b)
        ax.plot([b.value * scale] * len(th), th, linestyle="none", marker=marker,
                markersize=7, markerfacecolor="white", markeredgecolor="black",
                markeredgewidth=1.2, zorder=5, gid=f"bif-{b.kind}")
        ms = [leading_multiplier(m) for m in (b.multipliers_before, b.multipliers_after)
              if np.all(np.isfinite(m))]
        am.plot([b.value * scale] * len(ms), ms, linestyle="none", marker=marker,
                markersize=6, markerfacecolor="white", markeredgecolor="black", zorder=5)
        if annotate and b.kind == "period-doubling":
            for axis in (ax, am):
                axis.axvline(b.value * scale, color="0.55", linewidth=0.7, linestyle=":",
                             zorder=1)
            ax.text(b.value * scale, 0.985, f" {b.period}\u2192{2 * b.period} at "
                    f"{b.value * scale:.6g}", transform=ax.get_xaxis_transform(),
                    rotation=90, va="top", ha="right", fontsize=7)
    handles += [Line2D([], [], color="black", lw=1.6, label="continued orbit, stable"),
                Line2D([], [], color="black", lw=1.6, linestyle="--",
                       label="continued orbit, unstable")]
    kinds = {b.kind for b in result.bifurcations}
    for kind in _MARK:
        if kind in kinds:
            handles.append(Line2D([], [], linestyle="none", marker=_MARK[kind][0],
                                  markerfacecolor="white", markeredgecolor="black",
                                  label=_KIND_LABEL[kind]))
    return handles


def _orbit_theta_at(br: Branch, b: Bifurcation) -> np.ndarray:
    if len(br) == 0:
        return np.array([b.z[0]])
    i = int(np.argmin(np.abs(br.values - b.value)))
    return br.theta[i]


def _segments(ax, x, y, stable, *, lw, gid):
    """Solid where stable, dashed where not (split into runs that share their ends)."""
    x, y, stable = np.asarray(x), np.asarray(y), np.asarray(stable, dtype=bool)
    if x.size == 0:
        return
    start = 0
    for i in range(1, x.size + 1):
        if i == x.size or stable[i] != stable[start]:
            sl = slice(start, min(i + 1, x.size))
            ax.plot(x[sl], y[sl], color="black", linewidth=lw,
                    linestyle="-" if stable[start] else "--", gid=gid, zorder=3)
            start = i
