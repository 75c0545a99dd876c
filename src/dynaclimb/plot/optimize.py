"""Figures of a design optimisation (:mod:`dynaclimb.sweep.optimize`); plotting only."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from dynaclimb.sweep.optimize import OBJECTIVES, PENALTY, getattr_flat

__all__ = ["plot_convergence", "plot_search"]


def _shown(objective: str, score: np.ndarray) -> np.ndarray:
    """Scores back in the objective's own sign and units (NaN where infeasible)."""
    vals = -OBJECTIVES[objective] * np.asarray(score, float)
    vals[np.asarray(score) >= PENALTY] = np.nan
    return vals


def plot_convergence(result) -> Figure:
    """The best feasible objective after each generation, beside the baseline design."""
    obj = result.problem.objective
    best = _shown(obj, np.array(result.best_per_generation))
    fig = Figure(figsize=(6.5, 4.0), layout="constrained")
    ax = fig.add_subplot()
    gens = np.arange(1, len(best) + 1)
    ax.plot(gens, best, color="black", marker="o", markersize=3, gid="best",
            label="best feasible design")
    base = result.baseline.get(obj, np.nan)
    if np.isfinite(base):
        ax.axhline(base, color="black", linestyle="--", linewidth=1.0, gid="baseline",
                   label=f"{result.problem.base.name}")
    ax.set_xlabel("generation")
    ax.set_ylabel(obj)
    ax.grid(True, color="0.88", linewidth=0.5)
    ax.legend(fontsize=8)
    return fig


def plot_search(result) -> Figure:
    """Every evaluated design over the first two parameters: feasible ones shaded by the
    objective, infeasible ones as crosses, the best and the baseline marked."""
    names = result.problem.names
    X = result.history_x
    obj = result.problem.objective
    vals = _shown(obj, result.history_score)
    fig = Figure(figsize=(7.0, 5.0), layout="constrained")
    ax = fig.add_subplot()
    ok = result.feasible
    sc = ax.scatter(X[ok, 0], X[ok, 1], c=vals[ok], cmap="Greys", edgecolors="black",
                    linewidths=0.4, s=22, gid="feasible")
    if ok.any():
        fig.colorbar(sc, ax=ax, label=obj)
    ax.plot(X[~ok, 0], X[~ok, 1], linestyle="none", marker="x", color="0.45", markersize=4,
            gid="infeasible", label="infeasible (unstable, falls, torque, invalid)")
    ax.plot([result.x[0]], [result.x[1]], marker="*", markersize=14, color="white",
            markeredgecolor="black", linestyle="none", gid="best", label="best")
    base = [getattr_flat(result.problem.base, n) for n in names[:2]]
    ax.plot([base[0]], [base[1]], marker="s", markersize=8, color="white",
            markeredgecolor="black", linestyle="none", gid="baseline",
            label=result.problem.base.name)
    (lo0, hi0), (lo1, hi1) = result.problem.bounds[:2]
    ax.set_xlim(lo0, hi0)
    ax.set_ylim(lo1, hi1)
    ax.set_xlabel(names[0])
    ax.set_ylabel(names[1])
    ax.legend(fontsize=7, loc="best")
    return fig
