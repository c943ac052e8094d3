"""Where a sweep's runs execute: in process (serial) or on a Dask distributed cluster.

An executor takes :class:`TaskSpec` objects and yields ``(spec, result)`` pairs as runs
finish, in completion order; results are the dicts of :func:`simnet.sweep.task.run_task`.
Tasks may be submitted while results are being consumed (retries).

Dask: by default an embedded ``dask.distributed.LocalCluster`` with one single-threaded
worker process per core and no dashboard, started and stopped by the executor and set
up so that a run costs on a worker what it costs in a serial run
(:mod:`simnet.sweep.local_cluster`). With an ``address`` (or ``DASK_SCHEDULER_ADDRESS``)
it connects to a running scheduler instead (whose settings are its own)::

    dask scheduler --host 0.0.0.0 --port 8786            # on one machine
    dask worker tcp://HOST:8786 --nworkers 4 --nthreads 1  # on each worker machine
    simnet sweep study.yaml --address tcp://HOST:8786

On SLURM, ``dask-jobqueue`` starts the workers as batch jobs; point ``--address`` at its
scheduler (``SLURMCluster(cores=1, processes=1, memory="4GB").scale(jobs=N)`` then use
``cluster.scheduler_address``). Workers need simnet (the same version) installed and the
sweep folder on a shared filesystem at the same path: each run writes its own folder.
"""

from __future__ import annotations

import importlib.util
import os
from abc import ABC, abstractmethod
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import Any

from simnet.errors import InputError
from simnet.sweep import task as task_module
from simnet.sweep.keys import simnet_version

INSTALL_HINT = (
    "Dask is not installed: pip install 'simnet[dist]' (or pip install 'dask[distributed]'); "
    "--workers 0 runs the sweep serially without it"
)


class DaskMissingError(InputError):
    """Parallel execution was asked for but ``dask.distributed`` cannot be imported."""

    def __init__(self) -> None:
        super().__init__(INSTALL_HINT)


@dataclass(frozen=True)
class TaskSpec:
    """One attempt at one run (the arguments of :func:`~simnet.sweep.task.run_task`)."""

    key: str
    scenario_yaml: str
    base_dir: str
    out_dir: str
    attempt: int = 1

    def retry(self) -> TaskSpec:
        """The next attempt at the same run."""
        return replace(self, attempt=self.attempt + 1)


def failed_result(spec: TaskSpec, error: str) -> dict[str, Any]:
    """A ``run_task``-shaped result for a task that never returned (e.g. its worker died)."""
    return {
        "key": spec.key,
        "status": "failed",
        "error": error,
        "metrics": {},
        "wall_time_s": float("nan"),
        "worker": "",
    }


def cores() -> int:
    """Cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


def dask_available() -> bool:
    """Whether ``dask.distributed`` is installed (looked up without importing it)."""
    try:
        return importlib.util.find_spec("distributed") is not None
    except (ImportError, ValueError):  # a broken or blocked installation
        return False


class Executor(ABC):
    """Runs task specs; use as a context manager (``start`` on enter, ``close`` on exit)."""

    description: str = ""
    slots: int = 1

    def __enter__(self) -> Executor:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def start(self) -> None:  # noqa: B027 - optional hook
        """Acquire resources (start or connect to a cluster)."""

    def close(self) -> None:  # noqa: B027 - optional hook
        """Release them; pending tasks are cancelled."""

    @abstractmethod
    def submit(self, spec: TaskSpec) -> None:
        """Queue one task."""

    @abstractmethod
    def completed(self) -> Iterator[tuple[TaskSpec, dict[str, Any]]]:
        """Yield ``(spec, result)`` as tasks finish, until none is pending."""


class SerialExecutor(Executor):
    """Runs tasks one after the other in this process (``--workers 0``)."""

    description = "serial (in process)"
    slots = 1

    def __init__(self) -> None:
        self._queue: deque[TaskSpec] = deque()

    def submit(self, spec: TaskSpec) -> None:
        self._queue.append(spec)

    def completed(self) -> Iterator[tuple[TaskSpec, dict[str, Any]]]:
        while self._queue:
            spec = self._queue.popleft()
            yield (
                spec,
                task_module.run_task(spec.key, spec.scenario_yaml, spec.base_dir, spec.out_dir),
            )


class DaskExecutor(Executor):
    """Runs tasks on Dask distributed: an embedded LocalCluster, or a scheduler's address.

    Parameters
    ----------
    workers : int, optional
        Worker processes of the embedded cluster (default: one per core).
    address : str, optional
        Scheduler of an existing cluster (``tcp://host:8786``); ``workers`` is ignored.
    connect_timeout : float
        Seconds to wait for the scheduler and for its first worker.
    """

    def __init__(
        self, workers: int | None = None, address: str | None = None, connect_timeout: float = 30
    ) -> None:
        self.workers = workers or cores()
        self.address = address
        self.connect_timeout = connect_timeout
        self._cluster: Any = None
        self._client: Any = None
        self._pending: Any = None
        self._specs: dict[str, TaskSpec] = {}
        self._counter = 0
        if address:
            self.description = f"Dask scheduler {address}"
        else:
            self.description = f"Dask LocalCluster, {self.workers} worker processes"

    def start(self) -> None:
        if self._client is not None:  # already started
            return
        if not self.address and dask_available():
            from simnet.sweep.local_cluster import start_fork_server

            start_fork_server()  # it imports the run code while distributed loads here
        try:
            from distributed import Client, as_completed
        except ImportError:
            raise DaskMissingError() from None
        if self.address:
            try:
                self._client = Client(self.address, timeout=f"{self.connect_timeout}s")
            except (OSError, TimeoutError) as exc:
                raise InputError(
                    f"cannot reach the Dask scheduler at {self.address}: {exc}"
                ) from None
            try:
                self._client.wait_for_workers(1, timeout=self.connect_timeout)
            except TimeoutError:
                self.close()
                raise InputError(f"the Dask scheduler at {self.address} has no workers") from None
        else:
            from simnet.sweep.local_cluster import start_local_cluster

            self._cluster = start_local_cluster(self.workers)
            self._client = Client(self._cluster)
        self._check_workers()
        self.slots = max(1, sum(self._client.nthreads().values()))
        self._pending = as_completed([])

    def _check_workers(self) -> None:
        """Every worker imports simnet (warming it up) and has the driver's version."""
        try:
            self._client.run(task_module.warm_up)
            versions = self._client.run(simnet_version)
        except Exception as exc:
            self.close()
            raise InputError(
                f"Dask workers cannot run simnet ({type(exc).__name__}: {exc}); install simnet "
                "on every worker"
            ) from None
        mine = simnet_version()
        other = {w: v for w, v in versions.items() if v != mine}
        if other:
            self.close()
            worker, version = next(iter(other.items()))
            raise InputError(
                f"Dask worker {worker} has simnet {version}, this driver {mine}; "
                "install the same version everywhere"
            )

    def submit(self, spec: TaskSpec) -> None:
        self._counter += 1
        future = self._client.submit(
            task_module.run_task,
            spec.key,
            spec.scenario_yaml,
            spec.base_dir,
            spec.out_dir,
            key=f"simnet-run-{spec.key}-{spec.attempt}-{self._counter}",
            pure=False,
        )
        self._specs[future.key] = spec
        self._pending.add(future)

    def completed(self) -> Iterator[tuple[TaskSpec, dict[str, Any]]]:
        for future in self._pending:
            spec = self._specs.pop(future.key)
            try:
                result = future.result()
            except Exception as exc:  # the task never returned (worker died, cancelled)
                result = failed_result(spec, f"{type(exc).__name__}: {exc}")
            future.release()
            yield spec, result

    def close(self) -> None:
        if self._pending is not None:
            self._pending.clear()
            self._pending = None
        if self._client is not None:
            try:
                self._client.close()
            finally:
                self._client = None
        if self._cluster is not None:
            try:
                self._cluster.close()  # forked workers exit at once (no interpreter teardown)
            finally:
                self._cluster = None


class SharedExecutor(Executor):
    """One executor kept started across several sweeps (a study's tuning and test sweeps):
    each sweep's ``with executor:`` starts it the first time and leaves it running;
    :meth:`shutdown` releases it. Saves a cluster start and stop per sweep.

    Parameters
    ----------
    inner : Executor
        The executor shared (unstarted).
    """

    def __init__(self, inner: Executor) -> None:
        self.inner = inner
        self.description = inner.description
        self.started = False

    def start(self) -> None:
        if not self.started:
            self.inner.start()
            self.started = True
            self.slots = self.inner.slots

    def close(self) -> None:
        """End of one sweep: the driver has drained its tasks; the executor stays up."""

    def shutdown(self) -> None:
        """Release the inner executor (idempotent)."""
        if self.started:
            self.started = False
            self.inner.close()

    def submit(self, spec: TaskSpec) -> None:
        self.inner.submit(spec)

    def completed(self) -> Iterator[tuple[TaskSpec, dict[str, Any]]]:
        return self.inner.completed()


def choose_executor(workers: int | None, address: str | None) -> tuple[Executor, str | None]:
    """The executor for ``--workers`` / ``--address``, and a notice to print (or None).

    ``workers=0`` is serial; an address uses that scheduler; otherwise an embedded
    LocalCluster with ``workers`` (default one per core) processes. Without Dask the
    default falls back to serial with a notice; asking for workers or an address is
    an error naming the install command.
    """
    if workers is not None and workers < 0:
        raise InputError(f"--workers must be >= 0 (got {workers})")
    if address and workers == 0:
        raise InputError("--address and --workers 0 exclude each other")
    if workers == 0:
        return SerialExecutor(), None
    if not dask_available():
        if workers is None and not address:
            return SerialExecutor(), f"{INSTALL_HINT}; running serially"
        raise DaskMissingError()
    return DaskExecutor(workers=workers, address=address or None), None
