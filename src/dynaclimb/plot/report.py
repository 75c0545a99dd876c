"""A one-page, self-contained HTML report of a run: parameters, summary, figures, animation.

:func:`html_report` takes the trajectory (and, for Fig. 3, a second one in the
two-point gait); it never simulates.  Everything is embedded in the one file: the
figures as base64 PNG, the animation as a base64 GIF, the style sheet inline.  It links
to nothing outside itself.

:func:`comparison_rows` is the table ``dynaclimb simulate`` prints (full simulation vs
the closed form vs the paper); the report shows the same rows.  This module imports
matplotlib only inside the functions that draw.
"""

from __future__ import annotations

import base64
import html
import io
import math
from dataclasses import fields
from pathlib import Path
from typing import Any

from dynaclimb.model import analytic
from dynaclimb import params as P
from dynaclimb.analysis.metrics import Summary
from dynaclimb.params import ClimberParams
from dynaclimb.trajectory import Trajectory

__all__ = ["format_value", "comparison_rows", "parameter_rows", "html_report", "write_report",
           "FIGURE_CAPTIONS"]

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


def format_value(value: Any, unit: str = "", digits: int = 4) -> str:
    """A number as the tables print it: 4 significant digits and its unit; '-' for None/NaN."""
    if value is None:
        return "-"
    if isinstance(value, float):
        if math.isnan(value):
            return "-"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return f"{value:.{digits}g}{(' ' + unit) if unit else ''}"
    return str(value)


def _sampled(s: Summary) -> str:
    """Where the motor demands come from, when not from every steady leap."""
    if s.sampled_leaps == s.steady_leaps:
        return ""
    if s.sampled_leaps == 0:
        return "; no samples kept for the motor demands"
    return f"; motor demands over the last {s.sampled_leaps}"


def comparison_rows(p: ClimberParams, s: Summary, cf: analytic.ClosedForm | None
                    ) -> list[tuple[str, str, str, str]]:
    """(quantity, full simulation, closed form, paper) rows: what ``dynaclimb simulate`` prints."""
    f = format_value
    paper = analytic.PAPER_FIGURES.get(p.name, {})
    paper_dy = (f"{paper['dy_working_model']:g} m (Working Model 2D)" if "dy_working_model" in paper
                else f"{paper['dy_measured']:g} m (measured)" if "dy_measured" in paper else "-")
    rows = [
        ("dy_leap", f(s.dy_leap, "m"), f(cf.dy if cf else None, "m") + " (eq. 9)", paper_dy),
        ("theta_trans", f(s.theta_trans, "rad"), f(cf.theta_trans if cf else None, "rad") + " (eq. 10)",
         f(paper.get("theta_trans"), "rad")),
        ("flight_rise", f(s.flight_rise, "m"), f(cf.dy if cf else None, "m") + " (eq. 9)", "-"),
        ("leap_time", f(s.leap_time, "s"),
         f(cf.flight_time if cf else None, "s") + " (eq. 8, flight only)", "-"),
        ("lift-off phi", f(s.liftoff_phi, "rad"), "0 (assumed)", "-"),
        ("climb_rate", f(s.climb_rate, "m/s"),
         f(cf.dy / p.drive.half_period if cf else None, "m/s") + " (eq. 9 per pi/omega)", "-"),
        ("mu_required", f(s.mu_required), "inf (no slip assumed)", "-"),
        ("  while F_n > 5% of peak", f(s.mu_required_held), "-", "-"),
        ("  at impacts", f(s.mu_required_impact), "-", "-"),
        ("tau_peak", f(s.tau_peak, "N m"), "-", "-"),
        ("power_peak", f(s.power_peak, "W"), "-", "-"),
        ("energy_per_metre", f(s.energy_per_metre, "J/m"), "-", "-"),
    ]
    paper_gait = {"paper-sim": "period-1 (Fig. 6)", "paper-experiment": "periodic"}.get(p.name, "-")
    rows += [
        ("gait", s.gait, "period-1 (assumed)", paper_gait),
        ("leaps (steady)", f"{s.leaps} ({s.steady_leaps}){_sampled(s)}", "-", "-"),
        ("contacts seen", ", ".join(f"{k} x{v}" for k, v in s.contacts_seen.items()), "-", "-"),
        ("status", f"{s.status}: {s.message}", "-", "-"),
    ]
    return rows


def parameter_rows(p: ClimberParams) -> list[tuple[str, str, str, str, str]]:
    """(section, name, value, unit, meaning) of every parameter of ``p``."""
    docs = {(sec, name): (unit, doc) for sec, name, unit, _, doc in P.describe_fields()}
    rows = []
    for section in p.to_dict():
        if section == "name":
            continue
        obj = getattr(p, section)
        for fld in fields(obj):
            value = getattr(obj, fld.name)
            unit, doc = docs[(section, fld.name)]
            text = "unset" if value is None else format_value(float(value), digits=6)
            rows.append((section, fld.name, text, unit, doc))
    return rows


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


def _png(fig, dpi: int) -> bytes:
    import matplotlib

    from dynaclimb.plot.figures import STYLE

    buf = io.BytesIO()
    with matplotlib.rc_context(STYLE):
        fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()


def _data_uri(mime: str, data: bytes) -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def html_report(traj: Trajectory, *, two_point: Trajectory | None = None,
                gif: bytes | None = None, animation_note: str = "", dpi: int = 110) -> str:
    """The report of ``traj`` as one HTML string (figures and animation embedded).

    ``two_point`` adds Fig. 3 (panel b); ``gif`` is the animation
    (:func:`dynaclimb.plot.animate.gif_bytes`); without it the report has no animation.
    """
    from dynaclimb.plot import figures
    from dynaclimb.analysis.metrics import summarize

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
                     f'src="{_data_uri("image/png", _png(fig, dpi))}">'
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
