"""The embedded cluster: its workers' settings and the fork server they are forked from."""

from __future__ import annotations

import os
import sys
import time

import psutil
import pytest
from distributed import default_client

from simnet.sweep.executors import DaskExecutor
from simnet.sweep.local_cluster import fork_server_available


def _worker_state() -> dict[str, object]:
    """What a worker process reports about itself (run on each worker)."""
    import dask

    parent = psutil.Process(os.getppid())
    return {
        "pid": os.getpid(),
        "parent_cmdline": " ".join(parent.cmdline()),
        "profile": dask.config.get("distributed.worker.profile.enabled"),
        "tick": dask.config.get("distributed.admin.tick.interval"),
        "malloc_trim": os.environ.get("MALLOC_TRIM_THRESHOLD_"),
        "openblas": os.environ.get("OPENBLAS_NUM_THREADS"),
        "runner_loaded": "simnet.runner" in sys.modules,
    }


@pytest.mark.skipif(not fork_server_available(), reason="no fork server on this platform")
def test_workers_are_forked_ready_with_quiet_settings_and_exit_on_close() -> None:
    executor = DaskExecutor(workers=2)
    executor.start()
    try:
        states = list(default_client().run(_worker_state).values())
    except BaseException:
        executor.close()
        raise
    assert len(states) == 2
    for state in states:
        assert "multiprocessing.forkserver" in str(state["parent_cmdline"])
        assert "simnet.runner" in str(state["parent_cmdline"])  # the server's preload
        assert state["profile"] is False and state["tick"] == "1s"
        assert state["malloc_trim"] is None  # glibc's defaults, as in a serial run
        assert state["openblas"] == "1"
        assert state["runner_loaded"] is True
    pids = [int(str(s["pid"])) for s in states]
    executor.close()
    deadline = time.monotonic() + 10
    while any(psutil.pid_exists(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.05)  # a forked worker is reaped by the fork server, not by us
    assert not any(psutil.pid_exists(p) for p in pids)
