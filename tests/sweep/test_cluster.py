"""A real multi-process Dask cluster: ``dask scheduler`` and two ``dask worker`` processes."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import pandas as pd
import pytest

from simnet.cli import main
from tests.sweep.conftest import PYTHON, env_with_repo, free_port


def _dask_command(*args: str) -> list[str]:
    """``dask ARGS`` through the venv's interpreter (the ``dask`` entry point's module)."""
    return [PYTHON, "-m", "dask", *args]


def _stop(proc: subprocess.Popen[bytes]) -> None:
    """SIGTERM the process by its pid, SIGKILL it if it has not exited after 15 s."""
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(timeout=15)


def _wait_for_workers(address: str, n: int, procs: list[subprocess.Popen[bytes]]) -> None:
    from distributed import Client

    deadline = time.monotonic() + 90
    while True:
        for p in procs:
            assert p.poll() is None, f"a dask process exited early ({p.args})"
        try:
            with Client(address, timeout="5s") as client:
                client.wait_for_workers(n, timeout=max(1.0, deadline - time.monotonic()))
                return
        except (OSError, TimeoutError):
            if time.monotonic() > deadline:
                raise
            time.sleep(0.5)


@pytest.fixture()
def cluster(tmp_path: Path) -> Iterator[tuple[str, list[int]]]:
    """A scheduler and two single-threaded workers (no nanny) on 127.0.0.1 with free ports.

    Yields the scheduler address and the workers' pids; every process is stopped by pid.
    """
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = env_with_repo()
    logs = tmp_path / "dask-logs"
    logs.mkdir()
    procs: list[subprocess.Popen[bytes]] = []

    def start(name: str, *args: str) -> subprocess.Popen[bytes]:
        log = (logs / f"{name}.log").open("wb")
        proc = subprocess.Popen(_dask_command(*args), env=env, stdout=log, stderr=log,
                                cwd=tmp_path)  # fmt: skip
        procs.append(proc)
        return proc

    try:
        start("scheduler", "scheduler", "--host", "127.0.0.1", "--port", str(port),
              "--no-dashboard")  # fmt: skip
        workers = [
            start(f"worker{i}", "worker", address, "--host", "127.0.0.1", "--nthreads", "1",
                  "--no-nanny", "--no-dashboard", "--local-directory", str(tmp_path / f"w{i}"))
            for i in range(2)
        ]  # fmt: skip
        _wait_for_workers(address, 2, procs)
        yield address, [w.pid for w in workers]
    finally:
        for proc in reversed(procs):  # workers first, then the scheduler
            _stop(proc)


def test_sweep_on_an_external_scheduler_with_two_workers(
    cluster: tuple[str, list[int]],
    small_sweep_file: Path,
    serial_reference: Path,
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    address, worker_pids = cluster
    out = tmp_path / "remote"
    argv = [
        "sweep",
        str(small_sweep_file),
        "--address",
        address,
        "--out",
        str(out),
        "--export",
        "-q",
    ]
    assert main(argv) == 0
    for name in ("results.parquet", "results.csv", "summary.csv"):
        assert (out / name).read_bytes() == (serial_reference / name).read_bytes(), name
    timings = pd.read_csv(out / "timings.csv")
    pids = {int(w.split(":")[1]) for w in timings["worker"]}
    assert pids <= set(worker_pids)  # every run happened on the external workers
    # the address can also come from the environment
    monkeypatch.setenv("DASK_SCHEDULER_ADDRESS", address)
    env_out = tmp_path / "from-env"
    argv = ["sweep", str(small_sweep_file), "--out", str(env_out), "--set", "duration=1", "-q"]
    assert main([*argv, "--export"]) == 0
    timings = pd.read_csv(env_out / "timings.csv")
    assert len(timings) == 4
    assert {int(w.split(":")[1]) for w in timings["worker"]} <= set(worker_pids)
