"""The paper's figures (Figs. 3, 5, 6, 7, 9) and a time-series panel; plotting only, no physics.

Every function takes one or two :class:`~dynaclimb.trajectory.Trajectory` objects (it
never runs a simulation) and returns a :class:`matplotlib.figure.Figure`, built without
``pyplot`` so it works headless and never touches the caller's backend.  All figures
share one look, that of :mod:`dynaclimb.plot.style`: :data:`STYLE` (a small rcParams
dict applied with ``matplotlib.rc_context`` while a figure is built and written, never
globally) and the phase encodings :data:`PHASE_LINES` / :data:`PHASE_SHADING`, which tell
the phases apart by line style, width and hatching, so the figures read in black and white.

==================  ==========================================================================
function            figure
==================  ==========================================================================
``fig3_gaits``      the main body traced over time: (a) single support, (b) double support
``fig5_phase``      phase plots of one steady cycle, (a) theta vs theta_dot, (b) phi vs phi_dot,
                    tick marks every 10 ms along the curves
``fig6_phases``     the body's phase plot close up, impact / stance / flight marked
``fig7_com``        the CoM during two leaps beside the closed-form parabola, eqs. (4)-(8)
``fig9_filmstrip``  one full cycle in frames, and the configuration after each of nine cycles
``fig_timeseries``  CoM height, theta, phi, wall forces and motor torque, phases shaded
==================  ==========================================================================

Artists carry a ``gid`` (and axes a ``label``) so that tests and scripts can find what a
figure shows; each function's docstring lists them.

Fig. 7's closed-form parabola is launched from the *simulated* lift-off point (the CoM
at the last lift-off before each leap) with eq. (4)'s velocity and runs for eq. (8)'s
flight time T; the paper does not say where its Fig. 7 curve starts.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from matplotlib.figure import Figure

from dynaclimb.plot.figures.com import closed_form_leaps, fig7_com
from dynaclimb.plot.figures.filmstrip import fig9_filmstrip
from dynaclimb.plot.figures.gaits import fig3_gaits
from dynaclimb.plot.figures.phase import fig5_phase, fig6_phases
from dynaclimb.plot.figures.timeseries import fig_timeseries
from dynaclimb.plot.robot import RobotArtist, robot_extent
from dynaclimb.plot.samples import cycle_window, interpolate, leaps_per_cycle, phase_of, tick_times
from dynaclimb.plot.style import PHASE_LINES, PHASE_SHADING, STYLE, save_figure
from dynaclimb.trajectory import Trajectory

__all__ = [
    "STYLE",
    "PHASE_LINES",
    "PHASE_SHADING",
    "phase_of",
    "interpolate",
    "leaps_per_cycle",
    "cycle_window",
    "tick_times",
    "RobotArtist",
    "robot_extent",
    "closed_form_leaps",
    "fig3_gaits",
    "fig5_phase",
    "fig6_phases",
    "fig7_com",
    "fig9_filmstrip",
    "fig_timeseries",
    "paper_figures",
    "write_figures",
    "FORMATS",
]

FORMATS: tuple[str, ...] = ("png", "svg")
"""The formats :func:`write_figures` writes by default."""


# -- all of them --------------------------------------------------------------------------------

def paper_figures(traj: Trajectory, two_point: Trajectory | None = None) -> dict[str, Figure]:
    """Every figure of this module for ``traj`` (Fig. 3 only when ``two_point`` is given).

    Keys (file stems): ``fig3_gaits``, ``fig5_phase``, ``fig6_phases``, ``fig7_com``,
    ``fig9_filmstrip``, ``timeseries``.
    """
    figs: dict[str, Figure] = {}
    if two_point is not None:
        figs["fig3_gaits"] = fig3_gaits(traj, two_point)
    figs["fig5_phase"] = fig5_phase(traj)
    figs["fig6_phases"] = fig6_phases(traj)
    figs["fig7_com"] = fig7_com(traj)
    figs["fig9_filmstrip"] = fig9_filmstrip(traj)
    figs["timeseries"] = fig_timeseries(traj)
    return figs


def write_figures(figs: dict[str, Figure], out: str | Path, formats: Iterable[str] = FORMATS,
                  *, dpi: int = 150) -> list[Path]:
    """Save each figure as ``out/<name>.<format>`` for every format; returns the paths."""
    out = Path(out)
    return [save_figure(fig, out / f"{name}.{fmt}", dpi=dpi) for name, fig in figs.items()
            for fmt in formats]
