"""The ``dynaclimb`` command line: a thin layer over the library (no physics here)."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import math
import sys
from pathlib import Path
from typing import Any, Optional

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from dynaclimb import params as P
from dynaclimb.model import analytic
from dynaclimb.params import ClimberParams, ParameterError

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="Exact hybrid simulation of the dynamic single-actuator climbing robot, "
                       "beside the paper's closed-form model.")
console = Console(width=None if sys.stdout.isatty() else 120)

PresetOpt = typer.Option("paper-sim", "--preset", help=f"Parameter preset: {', '.join(P.PRESETS)}.")
ConfigOpt = typer.Option(None, "--config", help="TOML file of parameters applied over the preset.")
SetOpt = typer.Option(None, "--set", help="Override one parameter, NAME=VALUE (e.g. A=0.4 or "
                      "robot.l_p=0.06); repeatable. `dynaclimb params --list` lists the names.")
JsonOpt = typer.Option(False, "--json", help="Print one JSON object instead of a table.")


def _fail(message: str) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(2)


def _load(preset: str, config: Optional[Path], sets: Optional[list[str]]) -> ClimberParams:
    base = P.preset(preset)
    p = base
    if config is not None:
        p = P.load_toml(config, base=p)
    p = P.with_overrides(p, sets or [])
    if p != base and p.name == base.name:
        # the paper's figures belong to the unmodified preset only
        p = dataclasses.replace(p, name=f"{base.name} (modified)")
    return p


def _clean(obj: Any) -> Any:
    """JSON-safe copy: NaN and infinities become null (strict JSON has neither)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    return obj


def _fmt(value: Any, unit: str = "", digits: int = 4) -> str:
    from dynaclimb.plot.report import format_value  # one number format for the tables and the report

    return format_value(value, unit, digits)


def _closed_form_or_none(p: ClimberParams) -> analytic.ClosedForm | None:
    try:
        return analytic.closed_form(p)
    except ParameterError:
        return None


@app.command("analytic")
def analytic_cmd(preset: str = PresetOpt, config: Optional[Path] = ConfigOpt,
                 set_: Optional[list[str]] = SetOpt, as_json: bool = JsonOpt) -> None:
    """The paper's closed form: eq. (10) theta_trans, eq. (4) lift-off velocity, eq. (8) T, eq. (9) dy."""
    try:
        p = _load(preset, config, set_)
        cf = analytic.closed_form(p)
    except ParameterError as exc:
        _fail(str(exc))
    paper = analytic.PAPER_FIGURES.get(p.name, {})
    if as_json:
        typer.echo(json.dumps(_clean({"preset": p.name, **cf.to_dict(), "paper": paper})))
        return
    table = Table(title=f"closed form, {p.name}")
    for col in ("quantity", "closed form", "paper"):
        table.add_column(col)
    table.add_row("theta_trans, eq. (10)", _fmt(cf.theta_trans, "rad"), _fmt(paper.get("theta_trans"), "rad"))
    table.add_row("v_x at lift-off, eq. (4)", _fmt(cf.v_x, "m/s"), "-")
    table.add_row("v_y at lift-off, eq. (4)", _fmt(cf.v_y, "m/s"), "-")
    table.add_row("flight time T, eq. (8)", _fmt(cf.flight_time, "s"), "-")
    table.add_row("dy per leap, eq. (9)", _fmt(cf.dy, "m"), _fmt(paper.get("dy_eq9"), "m"))
    if "dy_working_model" in paper:
        table.add_row("dy, paper's Working Model 2D", "-", _fmt(paper["dy_working_model"], "m"))
    if "dy_measured" in paper:
        table.add_row("dy, paper's experiment", "-", _fmt(paper["dy_measured"], "m"))
    table.add_row("g_eff", _fmt(cf.g_eff, "m/s^2"), "-")
    console.print(table)


@app.command("simulate")
def simulate_cmd(preset: str = PresetOpt, config: Optional[Path] = ConfigOpt,
                 set_: Optional[list[str]] = SetOpt, as_json: bool = JsonOpt,
                 leaps: int = typer.Option(40, "--leaps", min=1, help="Leaps to simulate."),
                 t_end: Optional[float] = typer.Option(None, "--t-end", help="Stop at this time (s)."),
                 out: Optional[Path] = typer.Option(None, "--out", help="Write trajectory.npz, "
                                                    "params.toml, summary.json and climb.png (the "
                                                    "leaps whose samples are kept) here."),
                 record: int = typer.Option(200, "--record", min=1, help="Keep the dense samples "
                                            "of the last this many leaps only (all of them when "
                                            "--leaps is no more); every event is kept. The motor "
                                            "demands are taken over the steady leaps among them."),
                 stream: bool = typer.Option(False, "--stream", help="Summary only, for long runs: "
                                             "stream the leaps on the compiled engine in "
                                             "constant memory (no events or samples kept)."),
                 transient: int = typer.Option(0, "--transient", min=0, help="With --stream: "
                                               "leaps left out of the statistics.")
                 ) -> None:
    """Simulate the full hybrid model; summarise it beside the closed form and the paper."""
    from dynaclimb.simulation import budget, simulate
    from dynaclimb.analysis.metrics import summarize
    from dynaclimb.plot.report import comparison_rows

    if stream:
        if out is not None:
            _fail("--stream keeps no trajectory to write; drop --out, or --stream")
        _stream(preset, config, set_, as_json, leaps, t_end, transient)
        return
    try:
        p = _load(preset, config, set_)
        need, have = budget.estimate(p, leaps=leaps, t_end=t_end, record=record), budget.available()
        if need.bytes > have:
            raise ParameterError(f"--leaps {leaps}: the run would hold {need.describe()}, more than the "
                                 f"{budget.format_bytes(have)} of memory free; ask fewer leaps or a "
                                 "smaller --record, or use --stream (constant memory)")
        traj = simulate(p, leaps=leaps, t_end=t_end, record=record)
    except ParameterError as exc:
        _fail(str(exc))
    summary = summarize(traj)
    cf = _closed_form_or_none(p)
    paper = analytic.PAPER_FIGURES.get(p.name, {})
    if out is not None:
        _write_outputs(out, p, traj, summary)
    if as_json:
        typer.echo(json.dumps(_clean({"preset": p.name, **summary.to_dict(),
                                      "closed_form": cf.to_dict() if cf else None,
                                      "paper": paper, "wall_time": traj.stats.get("wall_time")})))
        return
    table = Table(title=f"{p.name}: full simulation vs closed form vs paper")
    for col in ("quantity", "full simulation", "closed form", "paper"):
        table.add_column(col)
    for row in comparison_rows(p, summary, cf):
        table.add_row(*row)
    console.print(table)
    if out is not None:
        drawn = ", climb.png" if len(traj.t) else " (no samples kept: no climb.png)"
        console.print(f"wrote {out}/trajectory.npz, params.toml, summary.json{drawn}")


def _stream(preset, config, set_, as_json, leaps, t_end, transient) -> None:
    """``simulate --stream``: running per-leap statistics from ``fast.stream``."""
    from dynaclimb.simulation import compiled as fast

    try:
        p = _load(preset, config, set_)
        s = fast.stream(p, leaps, t_end=t_end, transient=transient)
    except ParameterError as exc:
        _fail(f"--stream needs the compiled engine's model: {exc}")
    except fast.FastPathUnsupported as exc:
        _fail(f"--stream: {exc}; the compiled engine cannot stream this run, simulate it without --stream")
    rows = {name: dataclasses.asdict(getattr(s, name))
            for name in ("dy", "leap_time", "theta_trans", "flight_rise")}
    wall = s.stats.get("wall_time", math.nan)
    if as_json:
        typer.echo(json.dumps(_clean({"preset": p.name, "status": s.status, "message": s.message,
                                      "leaps": s.leaps, "events": s.events, "t": s.t,
                                      "transient": transient, **rows, "wall_time": wall,
                                      "leaps_per_second": s.leaps / wall if wall else None})))
        return
    units = {"dy": "m", "leap_time": "s", "theta_trans": "rad", "flight_rise": "m"}
    table = Table(title=f"{p.name}: {s.leaps} leaps streamed ({s.status}), statistics over the "
                        f"leaps after the first {transient}")
    for col in ("per leap", "count", "mean", "std", "min", "max"):
        table.add_column(col)
    for name, r in rows.items():
        table.add_row(f"{name} ({units[name]})", str(r["count"]),
                      *(_fmt(r[k], digits=6) for k in ("mean", "std", "min", "max")))
    console.print(table)
    console.print(f"{s.message}; {s.events} events; {wall:.2f} s, "
                  f"{s.leaps / wall:,.0f} leaps/s, nothing kept per leap")


def _write_outputs(out: Path, p: ClimberParams, traj, summary) -> None:
    out.mkdir(parents=True, exist_ok=True)
    traj.save(out / "trajectory.npz")
    P.save_toml(p, out / "params.toml")
    (out / "summary.json").write_text(json.dumps(_clean(summary.to_dict()), indent=2))
    if len(traj.t):  # a long run draws the leaps it kept the samples of
        from dynaclimb.plot.plots import plot_climb, save_figure

        save_figure(plot_climb(traj), out / "climb.png")


@app.command("limit-cycle")
def limit_cycle_cmd(preset: str = PresetOpt, config: Optional[Path] = ConfigOpt,
                    set_: Optional[list[str]] = SetOpt, as_json: bool = JsonOpt,
                    period: int = typer.Option(1, "--period", min=1, help="Leaps per period (P^n)."),
                    warmup: int = typer.Option(40, "--warmup", min=1,
                                               help="Leaps simulated for the initial guess.")) -> None:
    """Fixed point of the leap-to-leap return map, Floquet multipliers and stability."""
    from dynaclimb.analysis import limitcycle as lc

    try:
        p = _load(preset, config, set_)
        spinner = (console.status("Newton iterations on the return map...") if not as_json
                   else contextlib.nullcontext())
        with spinner:
            cyc = lc.limit_cycle(p, period=period, warmup_leaps=warmup, saltation=True)
    except (ParameterError, lc.MapError) as exc:
        _fail(str(exc))
    fp = cyc.fixed_point
    cf = _closed_form_or_none(p)
    out = {
        "preset": p.name,
        "fixed_point": {"theta": fp.z[0], "theta_dot": fp.z[1], "varphi": fp.z[2],
                        "landing_corner": cyc.details["corner"]},
        "period": fp.period, "converged": fp.converged, "residual": fp.residual,
        "newton_iterations": fp.iterations,
        "multipliers": [[float(m.real), float(m.imag)] for m in cyc.multipliers],
        "multipliers_abs": [float(abs(m)) for m in cyc.multipliers],
        "max_abs_multiplier": cyc.max_abs_multiplier,
        "leaps_to_decay_tenfold": cyc.leaps_to_decay_tenfold,
        "theta_trans": cyc.theta_trans, "theta_trans_eq10": cf.theta_trans if cf else None,
        "dy_leap": cyc.dy_leap, "leap_time": cyc.leap_time, "stable": cyc.stable,
        "jacobian": cyc.jacobian.tolist(),
        "multipliers_saltation": [[float(m.real), float(m.imag)]
                                  for m in cyc.details.get("multipliers_saltation", [])],
        "jacobian_agreement": cyc.details.get("jacobian_agreement"),
    }
    if as_json:
        typer.echo(json.dumps(_clean(out)))
        return
    table = Table(title=f"{p.name}: limit cycle of the leap-to-leap return map")
    for col in ("quantity", "value", "closed form / paper"):
        table.add_column(col)
    table.add_row("section point (theta, theta_dot, varphi)",
                  f"({fp.z[0]:.6g} rad, {fp.z[1]:.6g} rad/s, {fp.z[2]:.6g} rad)", "-")
    table.add_row("landing corner", cyc.details["corner"], "-")
    table.add_row("period (leaps)", str(fp.period), "1 (symmetric)")
    table.add_row("Newton residual", f"{fp.residual:.2e} ({fp.iterations} iterations)", "-")
    for i, m in enumerate(cyc.multipliers):
        table.add_row(f"multiplier {i + 1}", f"{m.real:+.6f} {m.imag:+.6f}i  (|{abs(m):.6f}|)", "-")
    if "jacobian_agreement" in cyc.details:
        lead = cyc.details["multipliers_saltation"][0]
        table.add_row("saltation-matrix multiplier 1", f"{lead.real:+.6f} {lead.imag:+.6f}i", "-")
        table.add_row("|DP_saltation - DP_fd| / |DP|", f"{cyc.details['jacobian_agreement']:.2e}",
                      "two independent Jacobians")
    table.add_row("stable", str(cyc.stable), "stable (observed)")
    table.add_row("leaps for tenfold decay", _fmt(cyc.leaps_to_decay_tenfold), "-")
    paper = analytic.PAPER_FIGURES.get(p.name, {})
    table.add_row("theta_trans", _fmt(cyc.theta_trans, "rad"),
                  f"{_fmt(cf.theta_trans if cf else None, 'rad')} (eq. 10); "
                  f"{_fmt(paper.get('theta_trans'), 'rad')} (paper)")
    table.add_row("dy_leap", _fmt(cyc.dy_leap, "m"), f"{_fmt(cf.dy if cf else None, 'm')} (eq. 9)")
    table.add_row("leap time", _fmt(cyc.leap_time, "s"), f"{_fmt(p.drive.half_period, 's')} (pi/omega)")
    console.print(table)


def _axis(spec: str, flag: str) -> tuple[str, list[float]]:
    """Parse NAME=START:STOP:COUNT or NAME=v1,v2,... into (name, values)."""
    from dynaclimb.sweep.space import parse_axis

    return parse_axis(spec, flag)


@app.command("stability-map")
def stability_map_cmd(preset: str = PresetOpt, config: Optional[Path] = ConfigOpt,
                      set_: Optional[list[str]] = SetOpt, as_json: bool = JsonOpt,
                      x: str = typer.Option("A=0.3:0.7:9", "--x", help="First parameter, "
                                            "NAME=START:STOP:COUNT or NAME=v1,v2,..."),
                      y: str = typer.Option("omega=50:90:9", "--y", help="Second parameter."),
                      metric: str = typer.Option("dy_leap", "--metric", help="Variable drawn: "
                                                 "dy_leap, climb_rate, max_abs_multiplier, ..."),
                      workers: int = typer.Option(2, "--workers", min=1, help="Processes."),
                      warmup: int = typer.Option(40, "--warmup", min=1, help="Leaps per design."),
                      out: Path = typer.Option(Path("out/stability-map.nc"), "--out",
                                               help="netCDF file of the map (an xarray Dataset)."),
                      png: Optional[Path] = typer.Option(None, "--png", help="Figure file "
                                                         "(default: --out with .png).")) -> None:
    """Gait, climb and largest Floquet multiplier over a grid of two parameters."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeRemainingColumn

    from dynaclimb.sweep import stability
    from dynaclimb.plot.plots import plot_stability_map, save_figure

    try:
        p = _load(preset, config, set_)
        (xn, xv), (yn, yv) = _axis(x, "--x"), _axis(y, "--y")
        for value in xv:
            P.with_overrides(p, [f"{xn}={value!r}"])
        for value in yv:
            P.with_overrides(p, [f"{yn}={value!r}"])
        if metric not in ("dy_leap", "climb_rate", "max_abs_multiplier", "theta_trans",
                          "leap_time", "period"):
            raise ParameterError(f"--metric {metric!r}: allowed: dy_leap, climb_rate, "
                                 "max_abs_multiplier, theta_trans, leap_time, period")
    except ParameterError as exc:
        _fail(str(exc))
    total = len(xv) * len(yv)
    with Progress("[progress.description]{task.description}", BarColumn(), MofNCompleteColumn(),
                  TimeRemainingColumn(), console=Console(stderr=True), disable=as_json,
                  transient=True) as bar:
        task = bar.add_task(f"{total} designs", total=total)
        ds = stability.stability_map(p, xn, xv, yn, yv, workers=workers, warmup_leaps=warmup,
                                     progress=lambda done, _: bar.update(task, completed=done))
    out.parent.mkdir(parents=True, exist_ok=True)
    stability.save_map(ds, out)
    png = png or out.with_suffix(".png")
    save_figure(plot_stability_map(ds, metric), png)
    gaits = [str(g) for g in ds["gait"].values.ravel()]
    counts = {g: gaits.count(g) for g in sorted(set(gaits))}
    stable = int(ds["stable"].values.sum())
    best = None
    dy = ds["dy_leap"].where(ds["stable"] == 1)
    if stable:
        idx = np.unravel_index(int(np.nanargmax(dy.values)), dy.shape)
        best = {yn: float(ds[yn].values[idx[0]]), xn: float(ds[xn].values[idx[1]]),
                "dy_leap": float(dy.values[idx])}
    summary = {"designs": total, "stable": stable, "gaits": counts, "best_stable": best,
               "out": str(out), "figure": str(png)}
    if as_json:
        typer.echo(json.dumps(_clean(summary)))
        return
    table = Table(title=f"{p.name}: stability map over {xn} x {yn}")
    table.add_column("gait")
    table.add_column("designs")
    for g, n in counts.items():
        table.add_row(g, str(n))
    table.add_row("stable (max |multiplier| < 1)", str(stable))
    if best:
        table.add_row("best stable dy_leap", f"{best['dy_leap']:.4g} m at {xn}={best[xn]:.4g}, "
                      f"{yn}={best[yn]:.4g}")
    console.print(table)
    console.print(f"wrote {out} and {png}")


@app.command("bifurcation")
def bifurcation_cmd(preset: str = PresetOpt, config: Optional[Path] = ConfigOpt,
                    set_: Optional[list[str]] = SetOpt, as_json: bool = JsonOpt,
                    param: str = typer.Option("l_p=0.05:0.07:21", "--param",
                                              help="Parameter to vary, NAME=START:STOP:COUNT or "
                                                   "NAME=v1,v2,..."),
                    brute: bool = typer.Option(True, "--brute/--no-brute",
                                               help="Brute force: simulate each value from rest."),
                    continuation: bool = typer.Option(True, "--continuation/--no-continuation",
                                                      help="Continue the period-1 fixed point "
                                                           "and the period-doubled branches."),
                    workers: int = typer.Option(2, "--workers", min=1, help="Processes for brute force."),
                    out: Path = typer.Option(Path("out/bifurcation.png"), "--out",
                                             help="Figure file (png, svg or pdf).")) -> None:
    """Bifurcation diagram in one parameter: steady landings and continued branches."""
    from dynaclimb.analysis import bifurcation as bf
    from dynaclimb.analysis.limitcycle import has_section
    from dynaclimb.plot.bifurcation import plot_bifurcation
    from dynaclimb.plot.plots import save_figure

    try:
        p = _load(preset, config, set_)
        name, values = _axis(param, "--param")
        for value in values:
            P.with_overrides(p, [f"{name}={value!r}"])
        if continuation and not has_section(p):
            raise ParameterError("bifurcation: continuation needs contact.e = 0 and contact.mu = "
                                 "inf (a sticking landing); use --no-continuation")
    except ParameterError as exc:
        _fail(str(exc))
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

    lines: list[str] = []
    brute_res = cont = None
    bar = Progress("[progress.description]{task.description}", BarColumn(), MofNCompleteColumn(),
                   TimeElapsedColumn(), console=console, disable=as_json, transient=False)
    with bar:
        if brute:
            task = bar.add_task(f"brute force ({workers} processes)", total=len(values))
            brute_res = bf.brute_force(p, name, values, processes=workers,
                                       progress=lambda done, _: bar.update(task, completed=done))
        if continuation:
            ctask = bar.add_task("continuation, period-1 branch", total=len(values))

            def log(line: str) -> None:
                lines.append(line)
                if not as_json:
                    bar.console.print(f"  {line}")

            def branch_progress(period: int, done: int, total: int) -> None:
                bar.update(ctask, description=f"continuation, period-{period} branch",
                           completed=done, total=total)

            try:
                cont = bf.continue_period1(p, name, values, log=log, progress=branch_progress)
            except Exception as exc:  # no cycle to start from is a result, not a crash
                lines.append(f"continuation failed: {exc}")
    fig = plot_bifurcation(cont, brute_res, title=f"{p.name}: bifurcations in {name}")
    save_figure(fig, out)
    bifs = []
    if cont is not None:
        for b in cont.bifurcations:
            bifs.append({"kind": b.kind, "value": b.value, "bracket": list(b.bracket),
                         "period": b.period, "smooth": b.smooth,
                         "multipliers": [[float(m.real), float(m.imag)] for m in b.multipliers]})
    cascade = [b.value for b in cont.cascade()] if cont is not None else []
    summary = {"preset": p.name, "parameter": name, "values": len(values), "bifurcations": bifs,
               "cascade": cascade,
               "feigenbaum": cont.feigenbaum().tolist() if cont is not None else [],
               "figure": str(out), "log": lines}
    if as_json:
        typer.echo(json.dumps(_clean(summary)))
        return
    span = f"{name} over {values[0]:g} .. {values[-1]:g}"
    if bifs:
        table = Table(title=f"{p.name}: bifurcations in {span}")
        for col in ("kind", f"{name}", "period", "multipliers"):
            table.add_column(col)
        for b in bifs:
            mult = ", ".join(f"{re:+.4f}{im:+.4f}i" if abs(im) > 1e-12 else f"{re:+.4f}"
                             for re, im in b["multipliers"])
            kind = b["kind"] + ("" if b["smooth"] else " (non-smooth)")
            table.add_row(kind, f"{b['value']:.7g}", str(b["period"]), mult)
        console.print(table)
    elif cont is not None:
        console.print(f"{p.name}: no bifurcation of the continued branches in {span}")
    if cont is not None:
        for br in cont.branches:
            if len(br.values):
                m = np.abs(br.multipliers[:, 0])
                console.print(f"period-{br.period} branch: {len(br.values)} points, "
                              f"{name} {br.values.min():.6g} .. {br.values.max():.6g}, "
                              f"max|multiplier| {m.min():.4f} .. {m.max():.4f}")
    if cascade:
        console.print(f"period-doubling cascade at {name} = {', '.join(f'{v:.6g}' for v in cascade)}")
    console.print(f"wrote {out}")


@app.command("export")
def export_cmd(fmt: str = typer.Argument(..., metavar="FORMAT", help="Export format: mjcf."),
               preset: str = PresetOpt, config: Optional[Path] = ConfigOpt,
               set_: Optional[list[str]] = SetOpt,
               out: Path = typer.Option(Path("robot.xml"), "--out", help="File to write."),
               timestep: Optional[float] = typer.Option(None, "--timestep",
                                                        help="MuJoCo option timestep (s).")) -> None:
    """Write the robot as another simulator's model: MuJoCo MJCF (see dynaclimb.export.mjcf)."""
    from dynaclimb.export import mjcf

    try:
        if fmt != "mjcf":
            raise ParameterError(f"export format {fmt!r} is unknown; allowed: mjcf")
        p = _load(preset, config, set_)
        settings = mjcf.MjcfSettings() if timestep is None else mjcf.MjcfSettings(timestep=timestep)
        text = mjcf.to_mjcf(p, settings)
    except ParameterError as exc:
        _fail(str(exc))
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    console.print(f"wrote {out} (MuJoCo MJCF of {p.name}; dynaclimb (x, y) is MuJoCo (x, z))")


@app.command("params")
def params_cmd(preset: str = PresetOpt, config: Optional[Path] = ConfigOpt,
               set_: Optional[list[str]] = SetOpt,
               save: Optional[Path] = typer.Option(None, "--save", help="Write the parameters as TOML."),
               list_: bool = typer.Option(False, "--list", help="List every parameter name, unit and range.")
               ) -> None:
    """Show, list or save the parameters (after --preset, --config and --set)."""
    if list_:
        table = Table(title="parameters: --set NAME=VALUE, or NAME = VALUE in its TOML section")
        for col in ("section", "name", "unit", "allowed", "meaning"):
            table.add_column(col)
        for row in P.describe_fields():
            table.add_row(*row)
        console.print(table)
        return
    try:
        p = _load(preset, config, set_)
    except ParameterError as exc:
        _fail(str(exc))
    if save is not None:
        P.save_toml(p, save)
        console.print(f"wrote {save}")
        return
    import tomli_w

    typer.echo(tomli_w.dumps(p.to_dict()))


from dynaclimb import cli_sweep  # noqa: E402,F401  (registers the sweep and optimize commands)
from dynaclimb import cli_figures  # noqa: E402,F401  (registers the figures, animate and report commands)


def main() -> None:
    """Entry point of the ``dynaclimb`` script."""
    try:
        app()
    except ParameterError as exc:  # any validation error that escaped a command
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)


if __name__ == "__main__":
    # run the imported module's app: cli_sweep registers its commands on that one, not on
    # this __main__ copy of the module
    from dynaclimb.cli import main as _main

    _main()
