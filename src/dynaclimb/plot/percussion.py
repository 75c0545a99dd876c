"""The centre-of-percussion study (:func:`dynaclimb.analysis.percussion.percussion_study`) drawn.

Plotting only: takes the study's Dataset and returns a ``matplotlib.figure.Figure`` (no
pyplot, no simulation).
"""

from __future__ import annotations

from matplotlib.figure import Figure

from dynaclimb.analysis.percussion import zero_crossings

__all__ = ["plot_percussion"]


def plot_percussion(ds) -> Figure:
    """A :func:`dynaclimb.analysis.percussion.percussion_study`: the steady post-impact body rate
    and the centre-of-percussion residual (*) against the varied parameter (top), with
    both zeros marked, and dy_leap (bottom)."""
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
