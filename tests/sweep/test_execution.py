"""Running sweeps: serial vs Dask, failures and retries, resuming after a killed driver."""

from __future__ import annotations

import json
import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import simnet.runner
from simnet.cli import main
from simnet.sweep.driver import MIN_WINDOW, run_sweep
from simnet.sweep.executors import DaskExecutor, Executor, SharedExecutor, TaskSpec
from simnet.sweep.expand import expand_sweep
from simnet.sweep.export import export_results
from simnet.sweep.store import ResultStore
from tests.sweep.conftest import PYTHON, QUICKSTART, env_with_repo, write

EXPORTS = ("results.parquet", "results.csv", "summary.csv")


def test_serial_reference_is_complete(serial_reference: Path, small_sweep_file: Path) -> None:
    table = pd.read_parquet(serial_reference / "results.parquet")
    plan = expand_sweep(small_sweep_file)
    assert list(table["key"]) == sorted(r.key for r in plan.runs)
    assert (table["status"] == "ok").all() and (table["attempts"] == 1).all()
    assert list(table.columns[:7]) == [
        "key", "fusion.policy", "seed", "status", "error", "attempts", "run_dir",
    ]  # fmt: skip
    for column in ("multicam_idf1", "mean_mota", "mean_idf1", "bytes_per_node_s"):
        values = table[column].to_numpy()
        assert np.isfinite(values).all(), column
    assert ((table["multicam_idf1"] >= 0) & (table["multicam_idf1"] <= 1)).all()
    for run_dir in table["run_dir"]:  # each run wrote its folder, metrics agree with the table
        metrics = json.loads((serial_reference / run_dir / "metrics.json").read_text())
        row = table[table["run_dir"] == run_dir].iloc[0]
        assert row["multicam_idf1"] == metrics["multicam"]["IDF1"]
    summary = pd.read_csv(serial_reference / "summary.csv")
    assert list(summary["fusion.policy"]) == ["mean", "orientation"]
    assert list(summary["n"]) == [2, 2]


def test_two_dask_workers_give_identical_tables(
    serial_reference: Path, small_sweep_file: Path, tmp_path: Path
) -> None:
    out = tmp_path / "dask"
    rc = main(
        ["sweep", str(small_sweep_file), "--workers", "2", "--out", str(out), "--export", "-q"]
    )
    assert rc == 0
    for name in EXPORTS:
        assert (out / name).read_bytes() == (serial_reference / name).read_bytes(), name
    timings = pd.read_csv(out / "timings.csv")
    assert timings["worker"].str.split(":").str[1].astype(int).ne(os.getpid()).all()


def test_a_failing_run_is_recorded_retried_once_and_the_others_finish(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep = write(
        tmp_path / "f.yaml",
        f"base: {QUICKSTART}\nset: {{duration: 1, world.n_walkers: 4}}\nseeds: [1, 2, 3]\n",
    )
    real = simnet.runner.execute
    calls: list[int] = []

    def flaky(loaded, out, progress=None):  # type: ignore[no-untyped-def]
        seed = loaded.scenario.seed
        calls.append(seed)
        if seed == 2:
            raise RuntimeError("injected failure")
        if seed == 3 and calls.count(3) == 1:
            raise OSError("transient")
        return real(loaded, out, progress)

    monkeypatch.setattr(simnet.runner, "execute", flaky)
    out = tmp_path / "out"
    assert main(["sweep", str(sweep), "--workers", "0", "--out", str(out), "-q"]) == 0
    assert sorted(calls) == [1, 2, 2, 3, 3]
    with ResultStore(out / "results.sqlite") as store:
        rows = {r["seed"]: r for r in store.rows()}
    assert (rows[1]["status"], rows[1]["attempts"]) == ("ok", 1)
    assert (rows[3]["status"], rows[3]["attempts"]) == ("ok", 2)
    assert (rows[2]["status"], rows[2]["attempts"]) == ("failed", 2)
    assert rows[2]["error"].startswith("RuntimeError: injected failure (at test_execution.py:")
    assert rows[2]["metrics"] == {}
    assert not (out / rows[2]["run_dir"]).exists()  # a failed run leaves no folder
    assert (out / rows[1]["run_dir"] / "metrics.json").is_file()
    printed = capsys.readouterr().out
    assert "3 runs: 3 ran now (2 ok, 1 failed, 2 retried)" in printed
    assert "[seed=2]: RuntimeError: injected failure" in printed
    # a rerun skips every recorded key; --retry-failed re-attempts the failed one (twice)
    calls.clear()
    assert main(["sweep", str(sweep), "--workers", "0", "--out", str(out), "-q"]) == 0
    assert calls == []
    assert main(["sweep", str(sweep), "-w", "0", "--out", str(out), "-q", "--retry-failed"]) == 0
    assert calls == [2, 2]


def _count_rows(db: Path) -> int:
    if not db.is_file():
        return 0
    try:
        with sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5) as conn:
            return conn.execute("SELECT count(*) FROM runs").fetchone()[0]
    except sqlite3.OperationalError:  # tables not created yet
        return 0


def test_resume_after_killing_the_driver(tmp_path: Path) -> None:
    sweep = write(
        tmp_path / "r.yaml",
        f"base: {QUICKSTART}\nset: {{duration: 1, world.n_walkers: 4}}\nseeds: 8\n",
    )
    out = tmp_path / "out"
    db = out / "results.sqlite"
    cmd = [PYTHON, "-m", "simnet.cli", "sweep", str(sweep), "-w", "0", "--out", str(out), "-q"]
    driver = subprocess.Popen(cmd, env=env_with_repo(), stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while _count_rows(db) < 2 and driver.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        os.kill(driver.pid, signal.SIGKILL)
    finally:
        driver.wait(timeout=30)
    assert driver.returncode == -signal.SIGKILL
    with ResultStore(db) as store:
        before = {r["key"]: r for r in store.rows()}
    assert 2 <= len(before) < 8
    mtimes = {
        k: (out / r["run_dir"] / "manifest.json").stat().st_mtime_ns for k, r in before.items()
    }

    assert main(["sweep", str(sweep), "-w", "0", "--out", str(out), "-q"]) == 0
    with ResultStore(db) as store:
        after = {r["key"]: r for r in store.rows()}
        sessions = store.sessions()
    planned = {r.key for r in expand_sweep(sweep).runs}
    assert set(after) == planned  # none missing; keys are unique by construction
    with sqlite3.connect(db) as conn:
        assert conn.execute("SELECT count(*), count(DISTINCT key) FROM runs").fetchone() == (8, 8)
    for key, row in before.items():  # finished runs were not recomputed
        assert after[key] == row
        assert (out / row["run_dir"] / "manifest.json").stat().st_mtime_ns == mtimes[key]
    assert [s["todo"] for s in sessions] == [8, 8 - len(before)]
    assert {r["session"] for k, r in after.items() if k not in before} == {2}
    assert sorted(p.name for p in (out / "runs").iterdir()) == sorted(planned)  # no leftovers


def test_without_dask_the_sweep_says_how_to_install_it_and_runs_serially(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep = write(
        tmp_path / "n.yaml", f"base: {QUICKSTART}\nset: {{duration: 1, world.n_walkers: 3}}\n"
    )
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    monkeypatch.delenv("DASK_SCHEDULER_ADDRESS", raising=False)
    assert main(["sweep", str(sweep), "--workers", "2", "--out", str(tmp_path / "a")]) == 2
    assert "pip install 'simnet[dist]'" in capsys.readouterr().err
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "b"), "-q"]) == 0
    captured = capsys.readouterr()
    assert "pip install 'simnet[dist]'" in captured.err and "running serially" in captured.err
    assert "1 ran now (1 ok" in captured.out
    assert main(["sweep", str(sweep), "--workers", "0", "--out", str(tmp_path / "c"), "-q"]) == 0


def test_one_driver_at_a_time_per_sweep_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    import fcntl

    sweep = write(tmp_path / "l.yaml", f"base: {QUICKSTART}\nset: {{duration: 1}}\n")
    out = tmp_path / "out"
    out.mkdir()
    with (out / ".lock").open("w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        assert main(["sweep", str(sweep), "-w", "0", "--out", str(out), "-q"]) == 2
    assert "another simnet sweep is running on this folder" in capsys.readouterr().err
    assert not (out / "results.sqlite").exists()


class _FakeExecutor(Executor):
    """Returns a result for each task at once, without running it; tracks the window."""

    description = "fake"
    slots = 1

    def __init__(self) -> None:
        self.pending: list[TaskSpec] = []
        self.most_pending = 0
        self.seen: list[tuple[str, int]] = []

    def submit(self, spec: TaskSpec) -> None:
        self.pending.append(spec)
        self.most_pending = max(self.most_pending, len(self.pending))

    def completed(self):  # type: ignore[no-untyped-def]
        while self.pending:
            spec = self.pending.pop(0)
            self.seen.append((spec.key, spec.attempt))
            yield spec, {"key": spec.key, "status": "ok", "error": "", "metrics": {"m": 1.0},
                         "wall_time_s": 0.0, "worker": "fake:0"}  # fmt: skip


def test_the_driver_keeps_a_bounded_window_and_records_every_run(tmp_path: Path) -> None:
    sweep = write(tmp_path / "w.yaml", f"base: {QUICKSTART}\nseeds: 30\n")
    plan = expand_sweep(sweep)
    fake = _FakeExecutor()
    report = run_sweep(plan, tmp_path / "out", fake)
    assert fake.most_pending <= MIN_WINDOW
    assert sorted(k for k, _ in fake.seen) == sorted(r.key for r in plan.runs)
    assert (report.ok, report.failed, report.skipped) == (30, 0, 0)
    with ResultStore(tmp_path / "out" / "results.sqlite") as store:
        assert len(store.finished()) == 30
    again = run_sweep(plan, tmp_path / "out", _FakeExecutor())
    assert (again.ok, again.skipped) == (0, 30)


class _CountingExecutor(_FakeExecutor):
    def __init__(self) -> None:
        super().__init__()
        self.starts = self.closes = 0

    def start(self) -> None:
        self.starts += 1

    def close(self) -> None:
        self.closes += 1


def test_a_shared_executor_starts_once_for_several_sweeps(tmp_path: Path) -> None:
    inner = _CountingExecutor()
    shared = SharedExecutor(inner)
    for i, seeds in enumerate((3, 5)):
        plan = expand_sweep(write(tmp_path / f"s{i}.yaml", f"base: {QUICKSTART}\nseeds: {seeds}\n"))
        report = run_sweep(plan, tmp_path / f"out{i}", shared)
        assert report.ok == seeds
    assert (inner.starts, inner.closes) == (1, 0)
    shared.shutdown()
    shared.shutdown()
    assert (inner.starts, inner.closes) == (1, 1)


def test_two_sweeps_on_one_dask_cluster_give_the_serial_tables(
    serial_reference: Path, small_sweep_file: Path, tmp_path: Path
) -> None:
    """The study's way: one LocalCluster kept up across sweeps; every sweep completes and
    exports the same tables as the serial reference."""
    shared = SharedExecutor(DaskExecutor(workers=2))
    try:
        for name in ("first", "second"):
            report = run_sweep(expand_sweep(small_sweep_file), tmp_path / name, shared)
            assert (report.ok, report.failed) == (4, 0)
            export_results(tmp_path / name)
    finally:
        shared.shutdown()
    for name in ("first", "second"):
        for export in EXPORTS:
            got = (tmp_path / name / export).read_bytes()
            assert got == (serial_reference / export).read_bytes(), (name, export)
