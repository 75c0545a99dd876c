"""``dynaclimb sweep`` and ``dynaclimb optimize``: design exploration from the command line.

Registered on :data:`dynaclimb.cli.app` (imported at the end of ``cli.py``); a thin layer
over :mod:`dynaclimb.sweep` and :mod:`dynaclimb.optimize`.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from .cli import ConfigOpt, JsonOpt, PresetOpt, SetOpt, _clean, _fail, _fmt, _load, app, console
from .params import ParameterError

__all__: list[str] = []


def _progress_bar(as_json: bool, what: str):
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn,
                               TimeElapsedColumn, TimeRemainingColumn)

    return Progress(TextColumn(what), BarColumn(), MofNCompleteColumn(),
                    TextColumn("[red]{task.fields[failed]} failed"),
                    TextColumn("{task.fields[rate]}"), TimeElapsedColumn(),
                    TimeRemainingColumn(), console=console, disable=as_json)


@app.command("sweep")
def sweep_cmd(preset: str = PresetOpt, config: Optional[Path] = ConfigOpt,
              set_: Optional[list[str]] = SetOpt, as_json: bool = JsonOpt,
              grid: Optional[list[str]] = typer.Option(
                  None, "--grid", help="A grid axis, NAME=START:STOP:COUNT or NAME=v1,v2,...; "
                                       "repeatable (the grid is their product)."),
              samples: Optional[int] = typer.Option(
                  None, "--samples", help="Sample this many designs in --bounds instead of a grid."),
              method: str = typer.Option("lhs", "--method", help="Sampling: lhs or random."),
              bounds: Optional[list[str]] = typer.Option(
                  None, "--bounds", help="A sampled parameter's range, NAME=LO:HI; repeatable."),
              seed: int = typer.Option(0, "--seed", help="Seed of the sampling."),
              out: Path = typer.Option(Path("out/sweep.zarr"), "--out",
                                       help="Zarr store; an existing one with the same "
                                            "arguments is resumed."),
              workers: int = typer.Option(2, "--workers", min=1,
                                          help="Local Dask worker processes."),
              scheduler: Optional[str] = typer.Option(
                  None, "--scheduler", help="Address of an existing Dask scheduler "
                                            "(e.g. tcp://host:8786) instead of a local cluster."),
              chunk: Optional[int] = typer.Option(None, "--chunk", min=1,
                                                  help="Designs per task (default: automatic)."),
              warmup: int = typer.Option(40, "--warmup", min=4,
                                         help="Leaps simulated per design before the steady state."),
              floquet: bool = typer.Option(True, "--floquet/--no-floquet",
                                           help="Find each gait's limit cycle and multipliers."),
              plot: Optional[str] = typer.Option(
                  "dy_leap", "--plot", help="Metric to draw over the first two grid parameters "
                                            "(PNG beside the store); 'none' for no figure.")) -> None:
    """Evaluate many designs on Dask into a resumable Zarr store."""
    from . import sweep
    from .sweep import store

    try:
        base = _load(preset, config, set_)
        if grid and samples is not None:
            raise ParameterError("give either --grid or --samples with --bounds, not both")
        if samples is not None:
            space = sweep.samples([sweep.parse_bounds(b) for b in bounds or []], samples,
                                  method, seed)
        else:
            space = sweep.grid([sweep.parse_axis(g) for g in grid or []])
        if plot not in (None, "none") and plot not in sweep.FLOAT_METRICS:
            raise ParameterError(f"--plot {plot!r} is unknown; allowed: none, "
                                 f"{', '.join(sweep.FLOAT_METRICS)}")
        settings = sweep.Settings(warmup_leaps=warmup, floquet=floquet)
        bar = _progress_bar(as_json, f"sweep ({space.size} designs)")
        with bar:
            task = bar.add_task("sweep", total=space.size, failed=0, rate="")
            import time

            t0, start_done = time.perf_counter(), [None]

            def tick(done: int, total: int, failed: int) -> None:
                if start_done[0] is None:
                    start_done[0] = done
                dt = time.perf_counter() - t0
                new = done - start_done[0]
                rate = f"{new / dt:.2f} designs/s" if dt > 0 and new else ""
                bar.update(task, completed=done, failed=failed, rate=rate)

            summary = sweep.run_sweep(base, space, out, settings=settings, workers=workers,
                                      scheduler=scheduler, chunk=chunk, progress=tick)
    except ParameterError as exc:
        _fail(str(exc))
    figure = None
    if plot not in (None, "none") and space.kind == "grid" and len(space.names) >= 1:
        from .plots import save_figure
        from .sweep_plots import plot_sweep

        figure = out.with_suffix(f".{plot}.png")
        save_figure(plot_sweep(store.load(out), plot), figure)
    result = summary.to_dict()
    result["figure"] = str(figure) if figure else None
    result["preset"] = base.name
    if as_json:
        typer.echo(json.dumps(_clean(result)))
        return
    table = Table(title=f"{base.name}: sweep of {', '.join(space.names)} -> {out}")
    table.add_column("quantity")
    table.add_column("value")
    table.add_row("designs", f"{summary.designs} ({summary.resumed} already done, "
                             f"{summary.computed} computed now)")
    table.add_row("wall time", f"{summary.wall_time:.1f} s ({summary.designs_per_second:.2f} "
                               f"designs/s on {workers if not scheduler else scheduler})")
    table.add_row("failed designs", f"{summary.failed} "
                  + (f"({', '.join(f'{k}: {v}' for k, v in summary.reasons.items())})"
                     if summary.reasons else ""))
    table.add_row("stable climbing designs", str(summary.stable))
    for gait, count in sorted(summary.gaits.items(), key=lambda kv: -kv[1]):
        table.add_row(f"  gait: {gait}", str(count))
    if summary.best:
        b = summary.best
        where = ", ".join(f"{n} = {_fmt(b[n])}" for n in space.names)
        table.add_row("fastest stable design", f"{where}: climb_rate {_fmt(b['climb_rate'], 'm/s')}, "
                      f"dy_leap {_fmt(b['dy_leap'], 'm')}, max|multiplier| "
                      f"{_fmt(b['max_abs_multiplier'])}")
    if figure:
        table.add_row("figure", str(figure))
    console.print(table)
