"""Figures of a sweep (:mod:`dynaclimb.sweep`): maps over two parameters, curves over one.

Plotting only: every function takes the Dataset of :func:`dynaclimb.sweep.load` and
returns a ``matplotlib.figure.Figure`` (no pyplot, no simulation).
"""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from dynaclimb.plot.plots import plot_stability_map

__all__ = ["plot_sweep", "plot_sweep_map", "plot_sweep_curve", "plot_percussion", "stable_mask"]

_CLOSED_FORM = {"dy_leap": "dy_closed_form", "theta_trans": "theta_trans_closed_form"}


def stable_mask(ds) -> np.ndarray:
    """A periodic climbing gait whose largest |multiplier| is below 1."""
    with np.errstate(invalid="ignore"):
        return (ds["max_abs_multiplier"].values < 1.0) & (ds["dy_leap"].values > 0)


def _varied(ds) -> list[str]:
    return [d for d in ds["dy_leap"].dims if ds.sizes[d] > 1]


def _fixed_rest(ds, keep: list[str]):
    """``ds`` at the first value of every dimension not in ``keep``, and a note of those."""
    rest = {d: 0 for d in ds["dy_leap"].dims if d not in keep}
    note = ", ".join(f"{d} = {float(ds[d].values[0]):g}" for d in rest)
    return ds.isel(rest), note


def plot_sweep_map(ds, metric: str = "dy_leap", x: str | None = None,
                   y: str | None = None) -> Figure:
    """``metric`` over two grid parameters with the stable region outlined (other swept
    parameters at their first value)."""
    varied = _varied(ds)
    x = x or varied[0]
    y = y or next(d for d in varied if d != x)
    sub, note = _fixed_rest(ds, [x, y])
    sub = sub.transpose(y, x)
    view = sub[[metric, "gait", "max_abs_multiplier", "dy_leap"]].copy()
    view["stable"] = ((y, x), stable_mask(view).astype(np.int8))
    view.attrs.update(x=x, y=y, base=(f"{ds.attrs.get('preset', '')} {note}").strip())
    return plot_stability_map(view, metric)


def plot_sweep_curve(ds, metric: str = "dy_leap", x: str | None = None) -> Figure:
    """``metric`` against one parameter; the paper's closed form beside it where it has one
    (eq. 9 for dy_leap, eq. 10 for theta_trans).  Stable designs are filled markers."""
    x = x or _varied(ds)[0]
    sub, note = _fixed_rest(ds, [x])
    xs = sub[x].values
    vals = sub[metric].values.astype(float)
    unit = sub[metric].attrs.get("units", "")
    scale = 1e3 if unit == "m" else 1.0
    shown = "mm" if scale == 1e3 else unit
    fig = Figure(figsize=(7.0, 4.5), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(xs, vals * scale, color="black", linewidth=1.5, gid="simulation",
            label="full simulation")
    stable = stable_mask(sub)
    ax.plot(xs[stable], vals[stable] * scale, linestyle="none", marker="o", color="black",
            markersize=4, gid="stable", label="stable period-n climbing")
    ax.plot(xs[~stable], vals[~stable] * scale, linestyle="none", marker="o",
            markerfacecolor="white", markeredgecolor="black", markersize=4, gid="unstable",
            label="other gait / unstable")
    if metric in _CLOSED_FORM:
        cf = sub[_CLOSED_FORM[metric]].values.astype(float)
        ax.plot(xs, cf * scale, color="black", linestyle="--", linewidth=1.2, gid="closed_form",
                label="closed form (eq. 9)" if metric == "dy_leap" else "closed form (eq. 10)")
    ax.set_xlabel(f"{x} ({sub[x].attrs.get('units', '')})")
    ax.set_ylabel(f"{metric} ({shown})")
    ax.grid(True, color="0.88", linewidth=0.5)
    ax.legend(fontsize=8)
    if note:
        ax.set_title(note, fontsize=9)
    return fig


def plot_sweep(ds, metric: str = "dy_leap") -> Figure:
    """A map when two or more parameters vary, otherwise a curve."""
    return plot_sweep_map(ds, metric) if len(_varied(ds)) >= 2 else plot_sweep_curve(ds, metric)


def plot_percussion(ds) -> Figure:
    """A :func:`dynaclimb.analysis.percussion.percussion_study`: the steady post-impact body rate
    and the centre-of-percussion residual (*) against the varied parameter (top), with
    both zeros marked, and dy_leap (bottom)."""
    from dynaclimb.analysis.percussion import zero_crossings

    name = ds.attrs["parameter"]
    x = ds[name].values
    unit = "mm" if name in ("l_p", "L", "W", "hinge_height", "d") else ""
    scale = 1e3 if unit else 1.0
    fig = Figure(figsize=(7.0, 6.0), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True, height_ratios=[2, 1])
    top.plot(x * scale, ds["theta_dot_after"].values, color="black", marker="o", markersize=3,
             gid="theta_dot_after", label="simulated post-impact body rate")
    top.axhline(0.0, color="0.4", linewidth=0.8)
    top.set_ylabel("theta_dot after impact (rad/s)")
    twin = top.twinx()
    twin.plot(x * scale, ds["residual"].values * 1e6, color="black", linestyle="--",
              gid="residual", label="(C-G).(G-B) - k^2 at the impact")
    twin.set_ylabel("residual of (*) (mm^2)")
    for z in zero_crossings(x, ds["theta_dot_after"].values):
        top.axvline(z * scale, color="black", linewidth=1.2, linestyle=":", gid="stops_dead")
        top.annotate(f"stops dead\n{name} = {z * scale:.2f}", (z * scale, 0), xytext=(5, 20),
                     textcoords="offset points", fontsize=7)
    for z in zero_crossings(x, ds["residual"].values):
        top.axvline(z * scale, color="0.5", linewidth=1.2, linestyle="-.", gid="relation_zero")
        top.annotate(f"relation (*)\n{name} = {z * scale:.2f}", (z * scale, 0), xytext=(5, -40),
                     textcoords="offset points", fontsize=7, color="0.3")
    lines = top.get_lines()[:1] + twin.get_lines()[:1]
    top.legend(lines, [ln.get_label() for ln in lines], fontsize=7, loc="upper left")
    bottom.plot(x * scale, ds["dy_leap"].values * 1e3, color="black", gid="dy_leap")
    bottom.set_ylabel("dy_leap (mm)")
    bottom.set_xlabel(f"{name} ({unit})" if unit else name)
    for ax in (top, bottom):
        ax.grid(True, color="0.88", linewidth=0.5)
    top.set_title(f"{ds.attrs.get('base', '')}: impact at the centre of percussion", fontsize=9)
    return fig
