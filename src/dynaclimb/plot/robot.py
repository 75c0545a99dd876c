"""The robot and its channel on an axes: body outlines, walls, the moving robot artist.

Shared by :mod:`dynaclimb.plot.climb`, the paper's figures (:mod:`dynaclimb.plot.figures`)
and the animation (:mod:`dynaclimb.plot.animate`), so the robot is drawn by one piece of
code everywhere.  Configurations are q = (x, y, theta, phi): the hinge (m), the body angle
and the pendulum angle relative to the body (rad).
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.patches import Circle, Polygon

from dynaclimb.model import kinematics as model

__all__ = ["RECTANGLE_ORDER", "body_outline", "bob_position", "walls", "RobotArtist", "robot_extent"]

RECTANGLE_ORDER: tuple[int, ...] = tuple(
    model.CORNERS.index(name) for name in ("bottom-left", "bottom-right", "top-right", "top-left"))
"""Indices into :data:`dynaclimb.model.kinematics.CORNERS` that walk the body's rectangle around."""

_BOB_RADIUS = 0.12
"""Radius of the drawn bob, as a fraction of the body width W (a marker, not a physical size)."""


def body_outline(q: np.ndarray, robot) -> np.ndarray:
    """The body's rectangle at ``q`` as a closed (5, 2) polyline (m), first corner repeated."""
    pts = model.corner_positions(np.asarray(q, dtype=float), robot)[list(RECTANGLE_ORDER)]
    return np.vstack([pts, pts[:1]])


def bob_position(q: np.ndarray, robot) -> np.ndarray:
    """The bob at ``q``: the hinge plus l_p (sin psi, cos psi), psi = theta + phi (m)."""
    q = np.asarray(q, dtype=float)
    psi = q[2] + q[3]
    return q[:2] + robot.l_p * np.array([math.sin(psi), math.cos(psi)])


def walls(ax, d: float, y_lo: float, y_hi: float, *, width: float, label: str | None = None) -> None:
    """The two walls x = -d/2, +d/2 as thick lines with hatched solid ``width`` beyond (gid ``walls``)."""
    for sgn in (-1.0, 1.0):
        ax.fill_betweenx([y_lo, y_hi], sgn * d / 2, sgn * (d / 2 + width), facecolor="0.92",
                         edgecolor="0.55", hatch="////", linewidth=0.0, zorder=0)
    ax.vlines([-d / 2, d / 2], y_lo, y_hi, colors="black", linewidths=1.6, gid="walls", zorder=3,
              label=label)


class RobotArtist:
    """The robot drawn on an axes (body rectangle, pendulum rod and bob, hinge); ``update(q)``.

    Used by :func:`dynaclimb.plot.figures.fig9_filmstrip` and by :mod:`dynaclimb.plot.animate`,
    which moves the same artists frame by frame.  gids: ``body``, ``pendulum``, ``bob``, ``hinge``.
    """

    def __init__(self, ax, robot, q: np.ndarray, *, zorder: int = 5) -> None:
        self.robot = robot
        self.body = Polygon(body_outline(q, robot)[:-1], closed=True, facecolor="0.8",
                            edgecolor="black", linewidth=1.0, hatch="...", zorder=zorder, gid="body")
        ax.add_patch(self.body)
        (self.rod,) = ax.plot([], [], color="black", linewidth=1.4, solid_capstyle="round",
                              zorder=zorder + 1, gid="pendulum")
        self.bob = Circle((0.0, 0.0), radius=_BOB_RADIUS * max(robot.W, 1e-3), facecolor="black",
                          edgecolor="black", zorder=zorder + 2, gid="bob")
        ax.add_patch(self.bob)
        (self.hinge,) = ax.plot([], [], linestyle="none", marker="o", markersize=3.5,
                                markerfacecolor="white", markeredgecolor="black",
                                zorder=zorder + 3, gid="hinge")
        self.update(q)

    def update(self, q: np.ndarray) -> None:
        """Move the artists to configuration ``q`` = (x, y, theta, phi)."""
        q = np.asarray(q, dtype=float)
        self.body.set_xy(body_outline(q, self.robot)[:-1])
        bob = bob_position(q, self.robot)
        self.rod.set_data([q[0], bob[0]], [q[1], bob[1]])
        self.bob.center = (float(bob[0]), float(bob[1]))
        self.hinge.set_data([q[0]], [q[1]])


def robot_extent(q: np.ndarray, robot) -> np.ndarray:
    """(x_min, x_max, y_min, y_max) of body and bob at ``q`` (m)."""
    pts = np.vstack([body_outline(q, robot), bob_position(q, robot)])
    r = _BOB_RADIUS * max(robot.W, 1e-3)
    return np.array([pts[:, 0].min() - r, pts[:, 0].max() + r, pts[:, 1].min() - r,
                     pts[:, 1].max() + r])
