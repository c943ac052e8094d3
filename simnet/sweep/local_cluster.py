"""The embedded Dask cluster of a sweep: worker processes that run as fast as a serial run.

Measured on 2 cores with Dask's defaults, 2 workers made a sweep of 40 quickstart runs
only 1.5x faster than one serial process. Where the time went, and what is set here:

- Each run took ~20 % more wall time on a worker than in the serial driver. The worker's
  event-loop thread woke ~300 times a second (statistical profiler every 10 ms, the
  event loop "tick" every 20 ms, memory monitor every 100 ms, system monitor every
  500 ms), each time taking the GIL from the run's thread: 500-1000 context switches
  per run against ~25 in a plain process. And the nanny starts workers with
  ``MALLOC_TRIM_THRESHOLD_=65536``, so glibc hands freed memory back to the kernel at
  once and maps it again on the next allocation: 50k page faults per run against 16k.
  :data:`DASK_CONFIG` turns the profiler off, lets the loops wake about once a second
  (memory is still watched each second, a dead worker still restarted) and leaves
  glibc its defaults, as in the serial run. A run's CPU time is then the same on a
  worker as in the serial driver.
- Start-up and shut-down: each spawned worker imported distributed and then simnet
  (~1.5 s of CPU each, both competing with the driver for the cores), and tore all of
  it down again when stopped (~0.4 s). Here the workers are forked from one
  multiprocessing fork server that imports them once (:data:`WORKER_PRELOAD`), while
  the driver starts the scheduler; a forked worker starts ready to run and exits
  without a teardown.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
from typing import Any

# Dask settings of the embedded cluster (set while it starts; the workers get them).
DASK_CONFIG: dict[str, Any] = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.admin.system-monitor.gil.enabled": False,
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
}

# Imported once by the fork server the workers are forked from: what a run needs.
WORKER_PRELOAD = ["distributed", "simnet.sweep.task", "simnet.runner", "simnet.sweep.summary"]

# The environment the fork server (so every worker) starts with, unless already set: one
# BLAS thread per worker, as Dask's nanny sets before it spawns a worker.
WORKER_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


def fork_server_available() -> bool:
    """Whether this platform can fork workers from a fork server (not on Windows)."""
    return "forkserver" in multiprocessing.get_all_start_methods()


def start_fork_server() -> None:
    """Start the fork server now; it imports :data:`WORKER_PRELOAD` in the background.

    Its imports overlap the driver's own start-up of the cluster (importing distributed,
    starting the scheduler and the nannies); the nannies then fork the workers from it.
    A server already running (an earlier cluster of this process) is reused. A no-op
    where there are no fork servers.
    """
    if not fork_server_available():
        return
    from multiprocessing import forkserver

    for name, value in WORKER_ENV.items():
        os.environ.setdefault(name, value)
    multiprocessing.get_context("forkserver").set_forkserver_preload(WORKER_PRELOAD)
    forkserver.ensure_running()


def start_local_cluster(workers: int) -> Any:
    """Start a LocalCluster of ``workers`` single-threaded worker processes, no dashboard.

    Parameters
    ----------
    workers : int
        Worker processes.

    Returns
    -------
    distributed.LocalCluster
        Running; the caller closes it.
    """
    start_fork_server()  # first: it imports while the driver imports distributed
    import dask
    from distributed import LocalCluster

    config = dict(DASK_CONFIG)
    if fork_server_available():
        config["distributed.worker.multiprocessing-method"] = "forkserver"
    with dask.config.set(config):  # a worker the nanny restarts later is spawned afresh
        return LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
