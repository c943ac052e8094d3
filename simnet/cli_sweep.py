"""``simnet sweep`` and ``simnet plot``: many scenario variants × seeds, and their figures.

``simnet sweep FILE`` expands a sweep file (:mod:`simnet.sweep.spec`), skips the runs the
sweep folder already holds, runs the rest (an embedded Dask LocalCluster by default,
``--workers 0`` serially, ``--address`` on an existing Dask scheduler) and records one
row per run in ``<sweep folder>/results.sqlite``. ``simnet plot SWEEP_DIR`` draws the
results (:mod:`simnet.sweep.plot`).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.console import Console
from rich.markup import escape

from simnet.errors import InputError

if TYPE_CHECKING:
    from simnet.sweep.driver import SweepReport
    from simnet.sweep.expand import SweepPlan

ADDRESS_ENV = "DASK_SCHEDULER_ADDRESS"


def sweep_cmd(
    file: Annotated[Path, typer.Argument(help="sweep YAML")],
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="sweep folder (default sweeps/<name>)")
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers", "-w", help="Dask worker processes (default: one per core); 0 = serial"
        ),
    ] = None,
    address: Annotated[
        str | None,
        typer.Option(
            "--address",
            help=f"Dask scheduler to use, e.g. tcp://host:8786 (default ${ADDRESS_ENV})",
        ),
    ] = None,
    dry_run: Annotated[bool, typer.Option("--dry-run", help="list the runs, run nothing")] = False,
    export: Annotated[
        bool, typer.Option("--export", help="write results.parquet/.csv and summary.csv at the end")
    ] = False,
    retry_failed: Annotated[
        bool, typer.Option("--retry-failed", help="run again the runs recorded as failed")
    ] = False,
    set_: Annotated[
        list[str] | None,
        typer.Option("--set", help="override a key in every run: --set duration=10 (repeatable)"),
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="no progress bar")] = False,
) -> None:
    """Run a sweep: every combination of its axes × seeds, resumable; results in SQLite.

    Default: an embedded Dask cluster, one worker process per core.
    --workers 0 runs serially in this process. On a cluster:
      dask scheduler                                   (on one machine)
      dask worker tcp://HOST:8786 --nthreads 1          (on each worker machine)
      simnet sweep FILE --address tcp://HOST:8786
    (on SLURM, dask-jobqueue's SLURMCluster starts the workers). Workers need
    the same simnet version and the sweep folder on a shared filesystem.
    """
    from simnet.sweep.expand import expand_sweep
    from simnet.targets import SWEEP, check

    plan = expand_sweep(file, list(set_ or []))  # bad input fails here, before any work
    sweep_dir = out if out is not None else Path("sweeps") / plan.name
    check(sweep_dir, SWEEP)  # absent, or an earlier sweep folder (resumed); else refused
    if dry_run:
        _print_plan(plan, sweep_dir)
        return
    from simnet.sweep.driver import run_sweep
    from simnet.sweep.executors import choose_executor
    from simnet.sweep.progress import RichSweepProgress, SweepProgress

    if address is None and workers != 0:
        address = os.environ.get(ADDRESS_ENV) or None
    executor, notice = choose_executor(workers, address)
    err = Console(stderr=True, soft_wrap=True, highlight=False)
    if notice:
        err.print(escape(notice), style="yellow")
    progress = SweepProgress() if quiet else RichSweepProgress(err)
    try:
        report = run_sweep(plan, sweep_dir, executor, retry_failed=retry_failed, progress=progress)
    except KeyboardInterrupt:
        err.print(f"interrupted: finished runs are recorded in {sweep_dir}; rerun to resume")
        raise typer.Exit(130) from None
    _print_report(report, executor.description, sweep_dir)
    if report.failed and not report.ok and not report.skipped:
        first = report.failures[0][1] if report.failures else ""
        print(
            f"simnet: all {report.failed} runs of the sweep failed; first error: {first}",
            file=sys.stderr,
        )
        raise typer.Exit(1)
    if export:
        from simnet.sweep.export import export_results

        for path in export_results(sweep_dir):
            print(f"wrote {path}")


def _print_plan(plan: SweepPlan, sweep_dir: Path) -> None:
    """Every run as one line of an aligned table, with its status in the sweep folder."""
    import pandas as pd

    from simnet.sweep.store import STORE_NAME, ResultStore

    status: dict[str, str] = {}
    if (sweep_dir / STORE_NAME).is_file():
        with ResultStore(sweep_dir / STORE_NAME, readonly=True) as store:
            status = store.finished()
    rows = []
    for run in plan.runs:
        row = {"#": run.index, "key": run.key}
        if plan.variants:
            row["variant"] = run.variant or ""
        row.update({a: _text(run.params[a]) for a in plan.axes})
        row["seed"] = run.seed
        row["status"] = {"ok": "done", "failed": "failed"}.get(status.get(run.key, ""), "to run")
        rows.append(row)
    todo = sum(1 for r in plan.runs if r.key not in status)
    print(pd.DataFrame(rows).to_string(index=False))
    print(f"sweep {plan.name}: {len(plan.runs)} runs, {todo} to run, "
          f"{len(plan.runs) - todo} recorded in {sweep_dir}")  # fmt: skip


def _text(value: object) -> str:
    from simnet.sweep.expand import yaml_value

    return value if isinstance(value, str) else yaml_value(value)


def _print_report(report: SweepReport, description: str, sweep_dir: Path) -> None:
    console = Console(soft_wrap=True, highlight=False)
    ran = report.ok + report.failed
    plural = "s" if report.planned != 1 else ""
    line = (
        f"{report.planned} run{plural}: {ran} ran now ({report.ok} ok, {report.failed} failed, "
        f"{report.retried} retried), {report.skipped} already recorded"
    )
    if ran:
        line += f"; {report.wall_s:.1f} s on {description}"
    console.print(line)
    for label, error in report.failures:
        console.print(f"[red]failed[/] {escape(f'[{label}]: {error}')}")
    if report.failures:
        console.print("rerun with --retry-failed to try the failed runs again")
    console.print(f"results: {sweep_dir / 'results.sqlite'}")


def plot_cmd(
    sweep_dir: Annotated[Path, typer.Argument(help="sweep folder (holding results.sqlite)")],
    x: Annotated[
        str | None, typer.Option("--x", help="x column: a swept key or a metric (bytes_per_node_s)")
    ] = None,
    y: Annotated[str | None, typer.Option("--y", help="y metric (default multicam_idf1)")] = None,
    hue: Annotated[
        str | None, typer.Option("--hue", help="one curve per value of this column (fusion.policy)")
    ] = None,
    figure: Annotated[
        str | None,
        typer.Option(
            "--figure",
            help="a named figure: accuracy-vs-bandwidth, dropout-topology, latency, pareto",
        ),
    ] = None,
    where: Annotated[
        list[str] | None,
        typer.Option("--where", help="keep rows with column=value (repeatable)"),
    ] = None,
    logx: Annotated[bool | None, typer.Option("--logx/--linx", help="log or linear x axis")] = None,
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="image file (default SWEEP_DIR/plots/…png)")
    ] = None,
    overwrite: Annotated[
        bool, typer.Option("--overwrite", help="replace existing image files at --out")
    ] = False,
) -> None:
    """Plot sweep results: mean over seeds with a 95 % interval, one curve per --hue value.

    Columns: the swept keys as written in the sweep file (fusion.policy), variant, seed,
    and the metrics: multicam_idf1/idp/idr, mean_mota, mean_idf1 (mean over cameras),
    sum_idsw, bytes_per_node_s, network_latency_s_p95, network_delivery_ratio, ... (every
    metric of metrics.json; see simnet.sweep.summary).
    """
    from simnet.sweep.plot import FIGURES, plot_figure, plot_xy
    from simnet.targets import IMAGE, check

    if figure is None and x is None:
        raise InputError(f"give --x (and --y, --hue) or --figure ({', '.join(FIGURES)})")
    if out is not None:  # the default SWEEP_DIR/plots/<name> is regenerated
        for suffix in IMAGE.suffixes:
            check(out.with_suffix(suffix), IMAGE, overwrite=overwrite)
    if figure is not None:
        paths = plot_figure(sweep_dir, figure, out=out, x=x, y=y, hue=hue, where=where or [])
    else:
        assert x is not None
        paths = plot_xy(
            sweep_dir, x, y or "multicam_idf1", hue, out=out, where=where or [], logx=logx
        )
    for path in paths:
        print(f"wrote {path}")


COMMANDS = {"sweep": sweep_cmd, "plot": plot_cmd}
