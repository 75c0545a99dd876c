"""The one look of every figure: the rc style, the phase encodings, and writing figures out.

:data:`STYLE` is a small rcParams dict applied with ``matplotlib.rc_context`` while a
figure is built (:func:`styled`) and while it is written (:func:`save_figure`,
:func:`png_bytes`), never globally, so the caller's matplotlib settings are left alone.
:data:`PHASE_LINES` and :data:`PHASE_SHADING` tell the phases apart by line style, width
and hatching, so the figures read in black and white.
"""

from __future__ import annotations

import functools
import io
from collections.abc import Callable
from pathlib import Path
from typing import Any

import matplotlib
from matplotlib.figure import Figure

__all__ = ["STYLE", "PHASE_LINES", "PHASE_SHADING", "styled", "save_figure", "png_bytes",
           "FIGURE_SUFFIXES"]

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
"""rcParams the figures are built and written under (``matplotlib.rc_context``)."""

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

_VECTOR_SUFFIXES = (".svg", ".pdf", ".eps", ".ps")
_RASTER_SUFFIXES = (".png", ".jpg", ".jpeg", ".tif", ".tiff", ".webp")
FIGURE_SUFFIXES: tuple[str, ...] = _RASTER_SUFFIXES + _VECTOR_SUFFIXES
"""File suffixes :func:`save_figure` writes (raster at a dpi, vector without one)."""


def styled(fn: Callable[..., Figure]) -> Callable[..., Figure]:
    """Build the figure under :data:`STYLE` (rc_context: no global rcParams change)."""

    @functools.wraps(fn)
    def wrapper(*args: Any, **kwargs: Any) -> Figure:
        with matplotlib.rc_context(STYLE):
            return fn(*args, **kwargs)

    return wrapper


def save_figure(fig: Figure, path: str | Path, *, dpi: int = 150) -> Path:
    """Write ``fig`` to ``path``; the suffix picks the format (png at ``dpi``; svg, pdf vector).

    Missing parent directories are created.  Returns the path written.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FIGURE_SUFFIXES:
        raise ValueError(f"unknown figure format {path.suffix!r} of {str(path)!r}; allowed: "
                         f"{', '.join(sorted(FIGURE_SUFFIXES))}")
    path.parent.mkdir(parents=True, exist_ok=True)
    kwargs = {"dpi": dpi} if suffix in _RASTER_SUFFIXES else {}
    with matplotlib.rc_context(STYLE):
        fig.savefig(path, format=suffix[1:], **kwargs)
    return path


def png_bytes(fig: Figure, *, dpi: int = 110) -> bytes:
    """``fig`` as PNG bytes (no software tag, so equal figures give equal bytes)."""
    buf = io.BytesIO()
    with matplotlib.rc_context(STYLE):
        fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()
