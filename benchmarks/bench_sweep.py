"""Sweep execution: 2 Dask workers against serial, scheduling overhead, re-invocation.

A sweep of 40 short quickstart runs (2 sharing policies × 5 loss rates × 4 seeds, 15
simulated seconds each, about a second of wall time on an idle core) is run three times
through the command line, each in a fresh process as a user would:

- ``simnet sweep FILE --workers 0`` (serial, in process);
- ``simnet sweep FILE --workers 2`` (embedded LocalCluster, 2 single-threaded workers;
  cluster start-up, warm-up and shutdown included);
- the same command again on the finished sweep (nothing to run).

Figures: wall times, ``speedup`` = serial / 2-worker wall time of the whole command
(goal ≥ 1.8 on 2 cores); ``speedup_execution`` the same over the execution phase only
(first run started to last run finished, so without interpreter start-up, imports and the
cluster's start and stop, which ``cluster_startup_s`` measures on its own);
``overhead_per_run_ms`` = mean time a worker spends between consecutive runs beyond the
run itself (dispatch, result transfer, recording; goal < 50 ms); ``run_time_ratio`` = the
runs' summed wall time on the workers over the same sum in the serial sweep (1 when a
run costs on a worker what it costs in the driver; see :mod:`simnet.sweep.local_cluster`
for what made it 1.2); ``rerun_s`` (goal < 2 s); whether the two results tables are
byte-identical; and the 1-minute load average before and after, since on a shared
machine other processes take cores from the workers.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from datetime import datetime
from itertools import pairwise
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from simnet.sweep.store import ResultStore  # noqa: E402

QUICKSTART = REPO / "scenarios" / "quickstart.yaml"
SWEEP = f"""\
name: bench
base: {QUICKSTART}
set: {{duration: 15}}
grid:
  fusion.policy: [mean, orientation]
  network.link.loss.p: [0.0, 0.1, 0.2, 0.3, 0.4]
seeds: 4
"""


def _sweep(args: list[str]) -> float:
    """Wall time of ``python -m simnet.cli sweep ARGS`` in a fresh process, s."""
    env = dict(os.environ, PYTHONPATH=str(REPO))
    env.pop("DASK_SCHEDULER_ADDRESS", None)
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "simnet.cli", "sweep", *args, "-q"],
        env=env, check=True, stdout=subprocess.DEVNULL, cwd=REPO,
    )  # fmt: skip
    return time.perf_counter() - start


def _phase(store_path: Path) -> tuple[float, float, float]:
    """From a finished sweep's store: (mean gap between consecutive runs on a worker
    beyond the run's own time, execution phase, sum of run times), all in s."""
    with ResultStore(store_path, readonly=True) as store:
        rows = list(store.rows())
    by_worker: dict[str, list[tuple[float, float]]] = {}
    for r in rows:
        t = datetime.fromisoformat(r["finished_at"]).timestamp()
        by_worker.setdefault(r["worker"], []).append((t, r["wall_time_s"]))
    gaps = []
    for runs in by_worker.values():
        runs.sort()
        gaps += [(t1 - t0) - w1 for (t0, _), (t1, w1) in pairwise(runs)]
    first_start = min(t - w for runs in by_worker.values() for t, w in runs)
    last_end = max(t for runs in by_worker.values() for t, _ in runs)
    total = sum(r["wall_time_s"] for r in rows)
    return sum(gaps) / max(1, len(gaps)), last_end - first_start, total


def cluster_startup_s() -> float:
    """Start, warm up (import simnet on every worker) and stop a 2-worker LocalCluster, s."""
    from simnet.sweep.executors import DaskExecutor

    start = time.perf_counter()
    with DaskExecutor(workers=2):
        pass
    return time.perf_counter() - start


def run() -> dict:
    """Measure and return the figures (see the module docstring)."""
    load_before = os.getloadavg()[0]
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as tmp:
        folder = Path(tmp)
        sweep = folder / "bench.yaml"
        sweep.write_text(SWEEP, encoding="utf-8")
        serial_s = _sweep(
            [str(sweep), "--workers", "0", "--out", str(folder / "serial"), "--export"]
        )
        parallel_s = _sweep(
            [str(sweep), "--workers", "2", "--out", str(folder / "parallel"), "--export"]
        )
        rerun_s = _sweep([str(sweep), "--workers", "2", "--out", str(folder / "parallel")])
        overhead_s, parallel_phase_s, run_total_s = _phase(folder / "parallel" / "results.sqlite")
        serial_overhead_s, serial_phase_s, serial_total_s = _phase(
            folder / "serial" / "results.sqlite"
        )
        identical = all(
            (folder / "serial" / n).read_bytes() == (folder / "parallel" / n).read_bytes()
            for n in ("results.parquet", "results.csv", "summary.csv")
        )
    return {
        "runs": 40,
        "cores": len(os.sched_getaffinity(0)),
        "serial_s": round(serial_s, 2),
        "workers2_s": round(parallel_s, 2),
        "speedup": round(serial_s / parallel_s, 3),
        "serial_execution_s": round(serial_phase_s, 2),
        "workers2_execution_s": round(parallel_phase_s, 2),
        "speedup_execution": round(serial_phase_s / parallel_phase_s, 3),
        "cluster_startup_s": round(cluster_startup_s(), 2),
        "run_time_sum_on_workers_s": round(run_total_s, 2),
        "run_time_sum_serial_s": round(serial_total_s, 2),
        "run_time_ratio": round(run_total_s / serial_total_s, 3),
        "overhead_per_run_ms": round(1000 * overhead_s, 1),
        "serial_overhead_per_run_ms": round(1000 * serial_overhead_s, 1),
        "rerun_s": round(rerun_s, 2),
        "identical_tables": identical,
        "load_avg_1min_before": round(load_before, 2),
        "load_avg_1min": round(os.getloadavg()[0], 2),
        "goals": {"speedup": ">= 1.8", "overhead_per_run_ms": "< 50", "rerun_s": "< 2"},
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))
