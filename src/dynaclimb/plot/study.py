"""The closed-form study's figures: two steady leaps of each preset, and dy_leap against each
generalisation (the runs of :mod:`dynaclimb.analysis.generalisations`).

Plotting only: both take the study's runs and return a ``matplotlib.figure.Figure`` built
under :data:`dynaclimb.plot.style.STYLE` (no pyplot, no simulation).
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure

from dynaclimb.analysis.generalisations import (BASE_VALUE, GROUP_UNITS, GROUP_VALUES, PRESETS,
                                                StudyRun, baseline)
from dynaclimb.model import analytic
from dynaclimb.params import preset
from dynaclimb.plot.samples import runs
from dynaclimb.plot.style import styled

__all__ = ["plot_steady_leaps", "plot_generalisations"]

_PRESET_LINES = ({"color": "black", "marker": "o", "linestyle": "-"},
                 {"color": "0.45", "marker": "s", "linestyle": "--"})
"""How each preset of the study is drawn (black and white: marker and dash tell them apart)."""


def _value_label(v: float) -> str:
    return "inf" if math.isinf(v) else f"{v:g}"


@styled
def plot_steady_leaps(results: dict[tuple, StudyRun]) -> Figure:
    """theta and phi (top), the CoM's height gain (middle) and the main corner's wall force
    (bottom) over the last two steady leaps of each preset's baseline run, contact shaded.

    Axes labels ``<preset>-angles``, ``<preset>-height``, ``<preset>-force``; gids ``theta``,
    ``phi``, ``com_height``, ``normal_force``, ``tangential_force``, ``contact``.
    """
    fig = Figure(figsize=(11, 8), layout="constrained")
    axes = fig.subplots(3, 2, sharex="col")
    for j, name in enumerate(PRESETS):
        res = baseline(results, name)
        d = res.plot
        if d is None:
            continue
        t = 1e3 * d.t
        for ax, what in zip(axes[:, j], ("angles", "height", "force")):
            ax.set_label(f"{name}-{what}")
            for a, b, touching in runs(d.contact):
                if touching:
                    ax.axvspan(t[a], t[b], color="0.88", lw=0, gid="contact")
        axes[0, j].plot(t, d.theta, color="black", gid="theta", label="theta (body)")
        axes[0, j].plot(t, d.phi, color="0.45", linestyle="--", gid="phi",
                        label="phi (pendulum, relative)")
        axes[0, j].axhline(0, color="black", lw=0.5)
        axes[0, j].set_ylabel("rad")
        axes[0, j].legend(loc="upper right")
        axes[0, j].set_title(f"{name}: last {d.leaps} steady leaps (grey: contact)")
        axes[1, j].plot(t, 1e3 * d.comy, color="black", gid="com_height")
        axes[1, j].set_ylabel("CoM height gain (mm)")
        axes[2, j].plot(t, d.Fn, color="black", gid="normal_force", label="F_n (normal)")
        axes[2, j].plot(t, np.abs(d.Ft), color="0.45", linestyle="--", gid="tangential_force",
                        label="abs(F_t) (tangential)")
        axes[2, j].set_ylabel("wall force (N)")
        axes[2, j].set_xlabel("time (ms)")
        axes[2, j].legend(loc="upper right")
    return fig


def _group_run(results: dict[tuple, StudyRun], name: str, group: str, v: float) -> StudyRun:
    return baseline(results, name) if v == BASE_VALUE[group] else results[(name, group, v)]


@styled
def plot_generalisations(results: dict[tuple, StudyRun]) -> Figure:
    """dy_leap of each preset as each generalisation leaves the idealisation, one panel per
    generalisation; eq. (9) dotted, an x at 0 where the run has no steady climb.

    Axes labels are the groups; gids ``dy_leap-<preset>``, ``no_climb-<preset>``,
    ``eq9-<preset>``.
    """
    groups = list(GROUP_VALUES)
    fig = Figure(figsize=(15, 3.6), layout="constrained")
    axes = fig.subplots(1, len(groups), sharey=True)
    for ax, group in zip(axes, groups):
        ax.set_label(group)
        values = GROUP_VALUES[group]
        for j, name in enumerate(PRESETS):
            style = _PRESET_LINES[j]
            rows = [_group_run(results, name, group, v) for v in values]
            ys = [1e3 * r.dy_leap if r.steady else np.nan for r in rows]
            fail = [i for i, r in enumerate(rows) if not r.steady]
            x = np.arange(len(values)) + (j - 0.5) * 0.12
            ax.plot(x, ys, gid=f"dy_leap-{name}", label=name, **style)
            ax.plot(x[fail], np.zeros(len(fail)), "x", color=style["color"], ms=9,
                    gid=f"no_climb-{name}")
            ax.axhline(1e3 * analytic.closed_form(preset(name)).dy, color=style["color"], ls=":",
                       lw=1, gid=f"eq9-{name}")
        ax.set_xticks(range(len(values)), [_value_label(v) for v in values], rotation=45)
        ax.set_xlabel(f"{group} ({GROUP_UNITS[group]})" if GROUP_UNITS[group] else group)
        ax.axhline(0, color="black", lw=0.5)
    axes[0].set_ylabel("dy_leap (mm)")
    axes[0].legend(loc="upper left")
    fig.suptitle("dy_leap as each generalisation leaves the idealisation (dotted: eq. 9; "
                 "x at 0: no steady climb)", fontsize=10)
    return fig
