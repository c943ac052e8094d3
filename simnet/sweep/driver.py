"""The sweep driver: plan → skip finished keys → execute → record each run as it ends.

Only the driver writes the results store. A run that fails is retried once (a second
attempt on any worker); if it fails again its error is recorded and the sweep carries
on. Rerunning a sweep skips every recorded key (``retry_failed`` re-attempts the failed
ones), so an interrupted sweep (Ctrl-C, a killed driver) loses at most the runs that
were in flight. Runs are handed to the executor longest first
(:mod:`simnet.sweep.schedule`), a few per worker slot at a time, so a sweep of any size
keeps the scheduler's memory small.
"""

from __future__ import annotations

import fcntl
import shutil
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from simnet.errors import InputError
from simnet.sweep.executors import Executor, TaskSpec
from simnet.sweep.expand import PlannedRun, SweepPlan
from simnet.sweep.keys import simnet_version
from simnet.sweep.progress import SweepProgress
from simnet.sweep.schedule import longest_first
from simnet.sweep.store import STORE_NAME, ResultStore

MAX_ATTEMPTS = 2  # a failed run is retried once
RUNS_DIR = "runs"
LOCK_NAME = ".lock"
WINDOW_PER_SLOT = 4  # runs submitted ahead per worker slot (bounded scheduler memory)
MIN_WINDOW = 8


@dataclass
class SweepReport:
    """What one invocation did.

    Attributes
    ----------
    planned : int
        Runs in the sweep.
    skipped : int
        Already recorded before this invocation (not run again).
    ok, failed : int
        Runs finished now, by outcome.
    retried : int
        Runs that needed a second attempt (whatever its outcome).
    wall_s : float
        Wall time of this invocation's execution phase, s.
    failures : list of (str, str)
        (run label, error) of each run that failed now.
    interrupted : bool
        The invocation was interrupted before every run finished.
    """

    planned: int
    skipped: int
    ok: int = 0
    failed: int = 0
    retried: int = 0
    wall_s: float = 0.0
    failures: list[tuple[str, str]] = field(default_factory=list)
    interrupted: bool = False


def run_dir_of(key: str) -> str:
    """Folder of a run, relative to the sweep folder."""
    return f"{RUNS_DIR}/{key}"


def _remove_partial_folders(runs: Path) -> None:
    """Temporary folders left by runs that were killed while writing."""
    if runs.is_dir():
        for leftover in runs.glob(".*.tmp-*"):
            shutil.rmtree(leftover, ignore_errors=True)
        for leftover in runs.glob(".*.old-*"):
            shutil.rmtree(leftover, ignore_errors=True)


@contextmanager
def _exclusive(sweep_dir: Path) -> Iterator[None]:
    """Hold an exclusive lock on the sweep folder: one driver at a time writes its store."""
    sweep_dir.mkdir(parents=True, exist_ok=True)
    with (sweep_dir / LOCK_NAME).open("w") as fh:
        try:
            fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise InputError("another simnet sweep is running on this folder", sweep_dir) from None
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def pending_runs(plan: SweepPlan, store: ResultStore, retry_failed: bool) -> list[PlannedRun]:
    """Runs of ``plan`` with no recorded result (or a failed one, if ``retry_failed``)."""
    done = store.finished()
    return [r for r in plan.runs if r.key not in done or (retry_failed and done[r.key] == "failed")]


def run_sweep(
    plan: SweepPlan,
    sweep_dir: Path,
    executor: Executor,
    *,
    retry_failed: bool = False,
    progress: SweepProgress | None = None,
) -> SweepReport:
    """Run every pending run of ``plan`` on ``executor``, recording results in ``sweep_dir``.

    Parameters
    ----------
    plan : SweepPlan
        The expanded sweep.
    sweep_dir : Path
        The sweep folder (``results.sqlite`` and ``runs/<key>/``); created if missing.
    executor : Executor
        Not yet started; started only if something is to be run.
    retry_failed : bool
        Also re-attempt runs recorded as failed.
    progress : SweepProgress, optional
        Receives progress events.

    Returns
    -------
    SweepReport
    """
    progress = progress or SweepProgress()
    sweep_dir = Path(sweep_dir).resolve()
    with _exclusive(sweep_dir), ResultStore(sweep_dir / STORE_NAME) as store:
        store.set_meta(
            {
                "name": plan.name,
                "axes": plan.axes,
                "variants": plan.variants,
                "simnet_version": simnet_version(),
            }
        )
        todo = pending_runs(plan, store, retry_failed)
        report = SweepReport(planned=len(plan.runs), skipped=len(plan.runs) - len(todo))
        if not todo:
            return report
        _remove_partial_folders(sweep_dir / RUNS_DIR)
        session = store.begin_session(
            str(plan.file), len(plan.runs), len(todo), executor.description
        )
        start = time.perf_counter()
        progress.start(plan.name, len(todo), report.skipped)
        try:
            with executor:
                _execute(plan, todo, sweep_dir, executor, store, session, report, progress)
        except KeyboardInterrupt:
            report.interrupted = True
            raise
        finally:
            report.wall_s = time.perf_counter() - start
            progress.stop()
    return report


def _execute(
    plan: SweepPlan,
    todo: list[PlannedRun],
    sweep_dir: Path,
    executor: Executor,
    store: ResultStore,
    session: int,
    report: SweepReport,
    progress: SweepProgress,
) -> None:
    """Keep a window of runs submitted (a few per worker slot, longest first), record each
    as it ends."""
    by_key = {r.key: r for r in todo}
    queue = iter(longest_first(todo))
    window = max(WINDOW_PER_SLOT * executor.slots, MIN_WINDOW)
    in_flight = 0

    def submit_next() -> None:
        nonlocal in_flight
        run = next(queue, None)
        if run is not None:
            out = sweep_dir / run_dir_of(run.key)
            executor.submit(TaskSpec(run.key, run.scenario_yaml, str(plan.base_dir), str(out)))
            in_flight += 1

    for _ in range(window):
        submit_next()
    progress.update(0, 0, min(in_flight, executor.slots))
    for spec, result in executor.completed():
        if result["status"] != "ok" and spec.attempt < MAX_ATTEMPTS:
            report.retried += 1
            executor.submit(spec.retry())
            continue
        in_flight -= 1
        run = by_key[spec.key]
        store.record(_row(run, spec, result, session))
        if result["status"] == "ok":
            report.ok += 1
        else:
            report.failed += 1
            report.failures.append((run.label(), result["error"]))
        submit_next()
        progress.update(report.ok + report.failed, report.failed, min(in_flight, executor.slots))


def _row(run: PlannedRun, spec: TaskSpec, result: dict[str, Any], session: int) -> dict[str, Any]:
    """The store row of a finished run."""
    return {
        "key": run.key,
        "idx": run.index,
        "variant": run.variant,
        "params": run.params,
        "seed": run.seed,
        "status": result["status"],
        "error": result["error"],
        "attempts": spec.attempt,
        "metrics": result["metrics"],
        "wall_time_s": result["wall_time_s"],
        "worker": result["worker"],
        "session": session,
        "run_dir": run_dir_of(run.key),
    }
