"""The figures' shared style, phase encodings, trajectory windows and robot drawing."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable
from typing import Any

import matplotlib
import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon

from dynaclimb.analysis import metrics
from dynaclimb.model import kinematics as model
from dynaclimb.plot.plots import RECTANGLE_ORDER
from dynaclimb.trajectory import Trajectory

STYLE: dict[str, Any] = {
    "font.size": 9.0,
    "axes.titlesize": 9.5,
    "axes.labelsize": 9.0,
    "legend.fontsize": 7.5,
    "legend.frameon": False,
    "xtick.labelsize": 8.0,
    "ytick.labelsize": 8.0,
    "xtick.direction": "in",
    "ytick.direction": "in",
    "axes.linewidth": 0.8,
    "lines.linewidth": 1.2,
    "lines.markersize": 4.0,
    "grid.color": "0.88",
    "grid.linewidth": 0.5,
    "hatch.linewidth": 0.6,
    "axes.prop_cycle": matplotlib.cycler(color=["black", "0.35", "0.6"]),
    "svg.fonttype": "path",
}
"""rcParams every figure of this module is built under (``matplotlib.rc_context``)."""

PHASE_LINES: dict[str, dict[str, Any]] = {
    "flight": dict(color="0.3", linewidth=1.0, linestyle=(0, (4.0, 2.0))),
    "stance": dict(color="black", linewidth=2.4, linestyle="-"),
    "two-point": dict(color="black", linewidth=2.4, linestyle=(0, (6.0, 1.5, 1.5, 1.5))),
    "wedged": dict(color="0.45", linewidth=3.2, linestyle=(0, (1.0, 1.0))),
    "impact": dict(color="black", linewidth=1.2, linestyle=(0, (1.0, 1.5))),
}
"""Line style of each phase in the phase plots (black and white: style and width, not hue)."""

PHASE_SHADING: dict[str, dict[str, Any]] = {
    "flight": dict(facecolor="0.9", edgecolor="none"),
    "two-point": dict(facecolor="none", edgecolor="0.5", hatch="xxx", linewidth=0.0),
    "wedged": dict(facecolor="none", edgecolor="0.5", hatch="////", linewidth=0.0),
}
"""Background of each phase in the time series (stance is left white)."""

_FORMATS = ("png", "svg")


def _styled(fn: Callable[..., Figure]) -> Callable[..., Figure]:
    """Build the figure under :data:`STYLE` (rc_context: no global rcParams change)."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Figure:
        with matplotlib.rc_context(STYLE):
            return fn(*args, **kwargs)

    return wrapper


def phase_of(label: str) -> str:
    """The phase of a mode label: flight, stance, two-point or wedged."""
    for kind in ("flight", "stance", "two-point", "wedged"):
        if label.startswith(kind):
            return kind
    return "stance"


def _require_samples(traj: Trajectory) -> None:
    """Raise a clear ValueError for a trajectory simulated without dense samples."""
    if len(traj.t) == 0:
        raise ValueError("the trajectory has no samples (it was simulated with record=False); "
                         "simulate with record=True to plot it")


def interpolate(traj: Trajectory, times: Iterable[float]) -> tuple[np.ndarray, np.ndarray]:
    """(q, q_dot) at ``times`` by linear interpolation of the dense samples.

    At an event time, where the samples hold the state before and after, the state
    after is returned.  Times outside the samples are clipped to the first / last one.
    """
    _require_samples(traj)
    t = np.asarray(traj.t, dtype=float)
    times = np.atleast_1d(np.asarray(list(times) if not isinstance(times, np.ndarray) else times,
                                     dtype=float))
    i = np.clip(np.searchsorted(t, times, side="right") - 1, 0, len(t) - 1)
    j = np.minimum(i + 1, len(t) - 1)
    span = t[j] - t[i]
    w = np.where(span > 0, (times - t[i]) / np.where(span > 0, span, 1.0), 0.0)
    w = np.clip(w, 0.0, 1.0)[:, None]
    q = (1 - w) * traj.q[i] + w * traj.q[j]
    qd = (1 - w) * traj.qd[i] + w * traj.qd[j]
    return q, qd


def leaps_per_cycle(traj: Trajectory) -> int:
    """Leaps after which the steady motion repeats exactly (mirror images not counted as equal).

    The steady period n of :func:`dynaclimb.analysis.metrics.summarize` counts mirror-normalised
    leaps; the state itself repeats after n leaps when n is even and after 2n when n is
    odd (the symmetric period-1 gait: one forcing period, two leaps).  2 when no steady
    gait was found.
    """
    n = metrics.summarize(traj).period
    if n <= 0:
        return 2
    return n if n % 2 == 0 else 2 * n


def cycle_window(traj: Trajectory, cycles: int = 1, *, end: int | None = None) -> tuple[float, float]:
    """(t0, t1) of ``cycles`` whole cycles, impact to impact, ending with leap ``end``.

    ``end`` indexes :func:`dynaclimb.analysis.metrics.leap_table` (default: the last completed
    leap).  With fewer leaps than asked, the window starts at the first leap.  Raises
    ``ValueError`` when the trajectory has no completed leap.
    """
    rows = metrics.leap_table(traj)
    if not rows:
        raise ValueError("the trajectory has no completed leap to take a cycle from")
    m = leaps_per_cycle(traj) * max(int(cycles), 1)
    last = len(rows) - 1 if end is None else (end % len(rows))
    first = max(last - m + 1, 0)
    return float(rows[first]["t_start"]), float(rows[last]["t_end"])


def tick_times(t0: float, t1: float, every: float = 0.01) -> np.ndarray:
    """t0, t0 + every, ... up to t1: the times of the tick marks along a phase curve (s)."""
    n = int(math.floor((t1 - t0) / every + 1e-9))
    return t0 + every * np.arange(n + 1)


def _window_indices(traj: Trajectory, window: tuple[float, float]) -> np.ndarray:
    t = np.asarray(traj.t)
    idx = np.flatnonzero((t >= window[0]) & (t <= window[1]))
    if idx.size < 2:
        raise ValueError(f"the window {window} holds fewer than two samples")
    return idx


def _labels(traj: Trajectory) -> np.ndarray:
    return np.array([phase_of(traj.modes[m]) for m in traj.mode], dtype=object)


def _runs(values: np.ndarray) -> list[tuple[int, int, Any]]:
    """(first, last, value) of each run of equal consecutive values."""
    out = []
    start = 0
    for k in range(1, len(values) + 1):
        if k == len(values) or values[k] != values[start]:
            out.append((start, k - 1, values[start]))
            start = k
    return out


def _walls(ax, d: float, y_lo: float, y_hi: float, *, width: float) -> None:
    """The two walls as thick lines with hatched solid beyond (gid ``walls``)."""
    for sgn in (-1.0, 1.0):
        ax.fill_betweenx([y_lo, y_hi], sgn * d / 2, sgn * (d / 2 + width), facecolor="0.92",
                         edgecolor="0.55", hatch="////", linewidth=0.0, zorder=0)
    ax.vlines([-d / 2, d / 2], y_lo, y_hi, colors="black", linewidths=1.6, gid="walls", zorder=3)


def _outline(q: np.ndarray, robot) -> np.ndarray:
    pts = model.corner_positions(np.asarray(q, dtype=float), robot)[list(RECTANGLE_ORDER)]
    return np.vstack([pts, pts[:1]])


class RobotArtist:
    """The robot drawn on an axes (body rectangle, pendulum rod and bob, hinge); ``update(q)``.

    Used by :func:`fig9_filmstrip` and by :mod:`dynaclimb.plot.animate`, which moves the same
    artists frame by frame.  gids: ``body``, ``pendulum``, ``bob``, ``hinge``.
    """

    def __init__(self, ax, robot, q: np.ndarray, *, zorder: int = 5) -> None:
        self.robot = robot
        scale = max(robot.W, 1e-3)
        self.body = Polygon(_outline(q, robot)[:-1], closed=True, facecolor="0.8", edgecolor="black",
                            linewidth=1.0, hatch="...", zorder=zorder, gid="body")
        ax.add_patch(self.body)
        (self.rod,) = ax.plot([], [], color="black", linewidth=1.4, solid_capstyle="round",
                              zorder=zorder + 1, gid="pendulum")
        self.bob = Circle((0.0, 0.0), radius=0.12 * scale, facecolor="black", edgecolor="black",
                          zorder=zorder + 2, gid="bob")
        ax.add_patch(self.bob)
        (self.hinge,) = ax.plot([], [], linestyle="none", marker="o", markersize=3.5,
                                markerfacecolor="white", markeredgecolor="black",
                                zorder=zorder + 3, gid="hinge")
        self.update(q)

    def update(self, q: np.ndarray) -> None:
        """Move the artists to configuration ``q`` = (x, y, theta, phi)."""
        q = np.asarray(q, dtype=float)
        self.body.set_xy(_outline(q, self.robot)[:-1])
        psi = q[2] + q[3]
        bob = q[:2] + self.robot.l_p * np.array([math.sin(psi), math.cos(psi)])
        self.rod.set_data([q[0], bob[0]], [q[1], bob[1]])
        self.bob.center = (float(bob[0]), float(bob[1]))
        self.hinge.set_data([q[0]], [q[1]])


def robot_extent(q: np.ndarray, robot) -> np.ndarray:
    """(x_min, x_max, y_min, y_max) of body and bob at ``q`` (m)."""
    q = np.asarray(q, dtype=float)
    psi = q[2] + q[3]
    bob = q[:2] + robot.l_p * np.array([math.sin(psi), math.cos(psi)])
    pts = np.vstack([_outline(q, robot), bob])
    r = 0.12 * max(robot.W, 1e-3)
    return np.array([pts[:, 0].min() - r, pts[:, 0].max() + r, pts[:, 1].min() - r,
                     pts[:, 1].max() + r])
