"""A one-page, self-contained HTML report of a run: parameters, summary, figures, animation.

The page names the dynaclimb version that made it and when (UTC), and the run's walls: the
environment's name with its wall segments and pegs, or the planes of ``[channel]``.

:func:`html_report` takes the trajectory (and, for Fig. 3, a second one in the
two-point gait); it never simulates.  Everything is embedded in the one file: the
figures as base64 PNG, the animation as a base64 GIF, the style sheet inline.  It links
to nothing outside itself.

:func:`dynaclimb.analysis.tables.comparison_rows` is the table ``dynaclimb simulate``
prints (full simulation vs the closed form vs the paper); the report shows the same rows.
"""

from __future__ import annotations

import base64
import html
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

import dynaclimb
from dynaclimb import params as P
from dynaclimb.analysis.metrics import summarize
from dynaclimb.analysis.tables import comparison_rows, parameter_rows
from dynaclimb.model import analytic
from dynaclimb.plot import figures
from dynaclimb.plot.scenery import environment_line
from dynaclimb.plot.style import png_bytes
from dynaclimb.trajectory import Trajectory

__all__ = ["html_report", "write_report", "FIGURE_CAPTIONS"]

FIGURE_CAPTIONS: dict[str, str] = {
    "fig3_gaits": "Fig. 3 style: the main body traced over two steady cycles, (a) this run, "
                  "(b) the double-support (two-point) gait.",
    "fig5_phase": "Fig. 5: phase plots of one steady cycle, (a) main body, (b) pendulum; "
                  "tick marks every 10 ms.",
    "fig6_phases": "Fig. 6: the main body's phase plot close up, with the impact, stance and "
                   "flight phases marked (from the event log and the mode of each sample).",
    "fig7_com": "Fig. 7: the CoM during two leaps, full simulation beside the closed form of "
                "eqs. (4), (5), (6), (8), launched from the simulated lift-off point.",
    "fig9_filmstrip": "Fig. 9 style: one full cycle (top) and the configuration at the end of "
                      "nine consecutive cycles (bottom).",
    "timeseries": "CoM height, theta, phi, the wall's forces and the motor torque; flight "
                  "shaded, two-point contact hatched, impacts dotted.",
}
"""Caption of each figure of :func:`dynaclimb.plot.figures.paper_figures`, by key."""


_CSS = """
body { font-family: sans-serif; max-width: 1100px; margin: 1.5em auto; padding: 0 1em;
       color: #111; line-height: 1.4; }
h1 { font-size: 1.5em; margin-bottom: 0.2em; } h2 { font-size: 1.15em; margin-top: 1.6em;
  border-bottom: 1px solid #999; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.55em; text-align: left; vertical-align: top; }
th { background: #eee; } td.num { white-space: nowrap; }
figure { margin: 1em 0; } figure img { max-width: 100%; height: auto; border: 1px solid #ddd; }
figcaption { font-size: 0.85em; color: #333; }
.cols { display: flex; gap: 1.5em; flex-wrap: wrap; align-items: flex-start; }
.note { font-size: 0.85em; color: #333; }
"""


def _table(header: tuple[str, ...], rows: list[tuple[str, ...]], num_cols: tuple[int, ...] = ()
           ) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = []
    for row in rows:
        cells = "".join(
            f'<td class="num">{html.escape(str(c))}</td>' if i in num_cols
            else f"<td>{html.escape(str(c))}</td>" for i, c in enumerate(row))
        body.append(f"<tr>{cells}</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _utc_now() -> str:
    """The time the report is made, UTC, ISO 8601 to the second (e.g. 2026-05-01T12:00:00Z)."""
    return datetime.now(timezone.utc).isoformat(timespec="seconds").replace("+00:00", "Z")


def _data_uri(mime: str, data: bytes) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def html_report(traj: Trajectory, *, two_point: Trajectory | None = None,
                gif: bytes | None = None, animation_note: str = "", dpi: int = 110) -> str:
    """The report of ``traj`` as one HTML string (figures and animation embedded).

    ``two_point`` adds Fig. 3 (panel b); ``gif`` is the animation
    (:func:`dynaclimb.plot.animate.gif_bytes`); without it the report has no animation.
    """
    p = traj.params
    s = summarize(traj)
    try:
        cf = analytic.closed_form(p)
    except P.ParameterError:
        cf = None
    figs = figures.paper_figures(traj, two_point)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>dynaclimb report: {html.escape(p.name)}</title>",
        f"<style>{_CSS}</style></head><body>",
        f"<h1>dynaclimb: {html.escape(p.name)}</h1>",
        f'<p class="note">Exact hybrid simulation of the single-actuator climbing robot '
        f"(Degani et al., \"A Dynamic Single Actuator Vertical Climbing Robot\"): "
        f"{s.leaps} leaps, t = {traj.t[0]:.3f} .. {traj.t[-1]:.3f} s, status "
        f"{html.escape(s.status)}; engine {html.escape(str(traj.stats.get('engine', '-')))}.</p>",
        f'<p class="note" id="environment">{html.escape(environment_line(p))}.</p>',
        f'<p class="note" id="identity">dynaclimb {html.escape(dynaclimb.__version__)}, '
        f"report made {_utc_now()}.</p>",
        '<div class="cols"><div>',
        "<h2>Full simulation vs closed form vs paper</h2>",
        _table(("quantity", "full simulation", "closed form", "paper"),
               comparison_rows(p, s, cf), num_cols=(1,)),
        "</div>",
    ]
    if gif is not None:
        parts += [
            "<div><h2>Animation</h2>",
            f'<figure><img id="animation" alt="animation of the climb" '
            f'src="{_data_uri("image/gif", gif)}">',
            f"<figcaption>{html.escape(animation_note)}</figcaption></figure></div>",
        ]
    parts.append("</div>")
    parts.append("<h2>Figures</h2>")
    for key, fig in figs.items():
        caption = FIGURE_CAPTIONS.get(key, key)
        parts.append(f'<figure><img id="{key}" alt="{html.escape(caption)}" '
                     f'src="{_data_uri("image/png", png_bytes(fig, dpi=dpi))}">'
                     f"<figcaption>{html.escape(caption)}</figcaption></figure>")
    parts += ["<h2>Parameters</h2>",
              _table(("section", "name", "value", "unit", "meaning"), parameter_rows(p),
                     num_cols=(2,)),
              "</body></html>"]
    return "\n".join(parts)


def write_report(path: str | Path, traj: Trajectory, **kwargs: Any) -> Path:
    """Write :func:`html_report` to ``path`` (parents created); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(html_report(traj, **kwargs), encoding="utf-8")
    return path
