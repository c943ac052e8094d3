"""``simnet run``: load, simulate, score, write, summarise."""

from __future__ import annotations

import contextlib
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from simnet.engine import RunResult, Simulation
from simnet.logs import TableStore
from simnet.metrics import run_metrics
from simnet.outputs import write_run
from simnet.preflight import build_simulation, check_budget
from simnet.scenario import LoadedScenario
from simnet.targets import RUN, claim


def default_out_dir(loaded: LoadedScenario) -> Path:
    """``runs/<name>-s<seed>`` under the current folder."""
    sc = loaded.scenario
    return Path("runs") / f"{sc.name}-s{sc.seed}"


def execute(
    loaded: LoadedScenario, out: Path | None, progress: Any = None
) -> tuple[RunResult, dict[str, Any], Path]:
    """Simulate ``loaded``, compute its metrics and write its run folder.

    The engine is built first (:func:`simnet.preflight.build_simulation`: a bad referenced
    file is reported at its scenario key before anything is simulated). The run's tables
    stream to Parquet in a temporary sibling of the run folder while the simulation goes
    (memory bounded in run length); :func:`write_run` moves them in.
    """
    out_dir = Path(out or default_out_dir(loaded))
    with _spooled(loaded, out_dir) as sim:
        return _finish(sim, loaded, out_dir, progress)


@contextlib.contextmanager
def _spooled(loaded: LoadedScenario, out_dir: Path) -> Iterator[Simulation]:
    """The engine of ``loaded``, streaming its tables to a temporary sibling of ``out_dir``."""
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    spool = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.spool-", dir=out_dir.parent))
    try:
        yield build_simulation(loaded, spool=spool)
    finally:
        shutil.rmtree(spool, ignore_errors=True)


def _finish(
    sim: Simulation, loaded: LoadedScenario, out_dir: Path, progress: Any
) -> tuple[RunResult, dict[str, Any], Path]:
    result = sim.run(progress)
    metrics = run_metrics(result) if loaded.scenario.output.metrics else {}
    return result, metrics, write_run(result, loaded, out_dir, metrics)


def run_loaded(
    loaded: LoadedScenario, out: Path | None, quiet: bool = False, overwrite: bool = False
) -> Path:
    """The ``simnet run`` command on a validated scenario.

    Before anything is simulated: the scenario's size is checked
    (:func:`simnet.preflight.check_budget`), the run folder is claimed
    (:func:`simnet.targets.claim`: absent, or an earlier run folder with ``overwrite``;
    locked against a concurrent run) and every referenced file is opened
    (:func:`simnet.preflight.build_simulation`).
    """
    check_budget(loaded)
    target = Path(out if out is not None else default_out_dir(loaded))
    with claim(target, RUN, overwrite=overwrite), _spooled(loaded, target) as sim:
        if quiet:
            return _finish(sim, loaded, target, None)[2]
        return _run_with_progress(sim, loaded, target)


def _run_with_progress(sim: Simulation, loaded: LoadedScenario, out: Path) -> Path:
    console = Console(stderr=True)
    duration = loaded.scenario.duration
    columns = (
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        TextColumn("{task.completed:.1f}/{task.total:.0f} s simulated"),
        TimeElapsedColumn(),
    )
    with Progress(*columns, console=console, transient=True) as bar:
        task = bar.add_task(loaded.scenario.name, total=duration)
        result, metrics, folder = _finish(sim, loaded, out, lambda t: bar.update(task, completed=t))
    Console().print(summary_table(result, metrics))
    Console().print(f"wrote [bold]{folder}[/] in {result.wall_time:.2f} s wall time")
    return folder


def summary_table(result: RunResult, metrics: dict[str, Any]) -> Table:
    """Per-camera figures of a finished run."""
    table = Table(title=f"{result.scenario.name} (seed {result.scenario.seed})")
    for col in ("camera", "frames", "detections", "MOTA", "IDF1", "IDSW", "sent", "received"):
        table.add_column(col, justify="right" if col != "camera" else "left")
    tables, cams = result.tables, metrics.get("cameras", {})
    det_counts = tables_read(tables, "detections", ["camera"]).groupby("camera").size()
    for sid, stats in result.node_stats.items():
        m = cams.get(sid, {})
        table.add_row(
            sid,
            str(stats["frames"]),
            str(int(det_counts.get(sid, 0))),
            _fmt(m.get("MOTA")),
            _fmt(m.get("IDF1")),
            _fmt(m.get("IDSW"), "d"),
            str(stats["sent"]),
            str(stats["received"]),
        )
    multi = metrics.get("multicam", {})
    net = metrics.get("network", {})
    if multi or net:
        table.caption = (
            f"multi-camera IDF1 {_fmt(multi.get('IDF1'))}   "
            f"bytes on air {_fmt(net.get('bytes_on_air_total'), 'd')}"
        )
    return table


def tables_read(tables: Any, name: str, columns: list[str]) -> Any:
    """Columns of a run table, read from its file when the run streamed it."""
    return tables.read(name, columns) if isinstance(tables, TableStore) else tables[name][columns]


def _fmt(v: Any, kind: str = "f") -> str:
    if v is None:
        return "-"
    return f"{int(v)}" if kind == "d" else f"{float(v):.3f}"
