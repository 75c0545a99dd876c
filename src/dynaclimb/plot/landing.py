"""The robot at one landing in its channel, as an image: the Gymnasium environment's frames.

:func:`landing_frame` draws the walls (and pegs) around the robot, the body, the rod and the
bob, off screen, and returns the pixels; :class:`LandingWindow` shows such frames one after
another in a matplotlib window (``render_mode="human"``).
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from dynaclimb.plot.robot import bob_position, body_outline
from dynaclimb.plot.scenery import draw_scenery

__all__ = ["landing_frame", "LandingWindow"]

BELOW, ABOVE, HALF_WIDTH = 0.12, 0.18, 0.1
"""m: the frame's extent below, above and to each side of the hinge."""


def landing_frame(params, q: np.ndarray, title: str = "") -> np.ndarray:
    """The robot of ``params`` at pose q (x, y, theta, phi) in its channel, as an (H, W, 3)
    uint8 image."""
    fig = Figure(figsize=(3.2, 4.8), dpi=80)
    canvas = FigureCanvasAgg(fig)  # drawn off screen, whatever pyplot's backend
    ax = fig.add_subplot()
    y_lo, y_hi = q[1] - BELOW, q[1] + ABOVE
    draw_scenery(ax, params, y_lo, y_hi, width=0.02)
    body = body_outline(q, params.robot)
    bob = bob_position(q, params.robot)
    ax.plot(body[:, 0], body[:, 1], color="tab:blue", linewidth=1.5)
    ax.plot([q[0], bob[0]], [q[1], bob[1]], color="0.3", linewidth=1.0)
    ax.plot([bob[0]], [bob[1]], "o", color="tab:red", markersize=5)
    ax.set_xlim(q[0] - HALF_WIDTH, q[0] + HALF_WIDTH)
    ax.set_ylim(y_lo, y_hi)
    ax.set_aspect("equal")
    if title:
        ax.set_title(title, fontsize=8)
    fig.tight_layout()
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()


class LandingWindow:
    """A matplotlib window that shows frames one after another, ``fps`` a second."""

    def __init__(self, fps: float) -> None:
        import matplotlib.pyplot as plt

        self._plt, self._pause = plt, 1.0 / fps
        plt.ion()
        self.fig, ax = plt.subplots()
        ax.set_axis_off()
        self._ax, self._img = ax, None

    def show(self, frame: np.ndarray) -> None:
        if self._img is None:
            self._img = self._ax.imshow(frame)
        else:
            self._img.set_data(frame)
        self.fig.canvas.draw_idle()
        self._plt.pause(self._pause)

    def close(self) -> None:
        self._plt.close(self.fig)
