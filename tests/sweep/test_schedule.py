"""The order runs are handed out in (longest expected first), and that it changes no result."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from simnet.sweep.driver import run_sweep
from simnet.sweep.executors import SerialExecutor, TaskSpec
from simnet.sweep.expand import expand_sweep
from simnet.sweep.export import export_results
from simnet.sweep.schedule import expected_cost, longest_first
from simnet.sweep.task import run_task
from tests.sweep.conftest import QUICKSTART, write

EXPORTS = ("results.parquet", "results.csv", "summary.csv")


def test_expected_cost_is_frames_times_one_plus_people(tmp_path: Path) -> None:
    sweep = write(
        tmp_path / "c.yaml",
        f"base: {QUICKSTART}\nset: {{duration: 15}}\n"
        "grid:\n  world.n_walkers: [0, 20]\n  sensors[0].camera.fps: [10, 25]\n",
    )
    costs = [expected_cost(r.scenario) for r in expand_sweep(sweep).runs]
    # 15 s x (10 + 10 + fps of the first camera) frames, x (1 + walkers)
    assert costs == [15 * 30 * 1, 15 * 45 * 1, 15 * 30 * 21, 15 * 45 * 21]


def test_longest_first_is_deterministic_and_keeps_the_plan_order_of_ties(
    tmp_path: Path,
) -> None:
    sweep = write(
        tmp_path / "o.yaml",
        f"base: {QUICKSTART}\ngrid:\n  duration: [1, 3, 2]\nseeds: [4, 5]\n",
    )
    plan = expand_sweep(sweep)
    assert [(r.scenario.duration, r.seed) for r in plan.runs] == [
        (1, 4), (1, 5), (3, 4), (3, 5), (2, 4), (2, 5),
    ]  # fmt: skip
    assert [r.index for r in longest_first(plan.runs)] == [2, 3, 4, 5, 0, 1]
    assert [r.index for r in longest_first(plan.runs[::-1])] == [2, 3, 4, 5, 0, 1]


class _RecordingExecutor(SerialExecutor):
    """Runs nothing: records the submission order and answers at once."""

    def __init__(self) -> None:
        super().__init__()
        self.submitted: list[str] = []

    def submit(self, spec: TaskSpec) -> None:
        self.submitted.append(spec.key)
        super().submit(spec)

    def completed(self) -> Iterator[tuple[TaskSpec, dict[str, Any]]]:
        while self._queue:
            spec = self._queue.popleft()
            yield spec, {"key": spec.key, "status": "ok", "error": "", "metrics": {"m": 1.0},
                         "wall_time_s": 0.0, "worker": "fake:0"}  # fmt: skip


def test_the_driver_submits_the_longest_runs_first(tmp_path: Path) -> None:
    sweep = write(
        tmp_path / "d.yaml",
        f"base: {QUICKSTART}\ngrid:\n  duration: [1, 3, 2]\nseeds: [4, 5]\n",
    )
    plan = expand_sweep(sweep)
    executor = _RecordingExecutor()
    run_sweep(plan, tmp_path / "out", executor)
    by_index = {r.index: r.key for r in plan.runs}
    assert executor.submitted == [by_index[i] for i in (2, 3, 4, 5, 0, 1)]


class _ShuffledExecutor(SerialExecutor):
    """Runs the queued tasks for real, in a random order (seeded)."""

    def __init__(self, seed: int) -> None:
        super().__init__()
        self.rng = np.random.default_rng(seed)
        self.order: list[str] = []

    def completed(self) -> Iterator[tuple[TaskSpec, dict[str, Any]]]:
        while self._queue:
            spec = self._queue[int(self.rng.integers(len(self._queue)))]
            self._queue.remove(spec)
            self.order.append(spec.key)
            yield spec, run_task(spec.key, spec.scenario_yaml, spec.base_dir, spec.out_dir)


def test_results_do_not_depend_on_the_execution_order(
    small_sweep_file: Path, serial_reference: Path, tmp_path: Path
) -> None:
    plan = expand_sweep(small_sweep_file)
    orders = []
    for seed in (1, 2):
        executor = _ShuffledExecutor(seed)
        out = tmp_path / f"shuffled{seed}"
        report = run_sweep(plan, out, executor)
        assert report.ok == len(plan.runs)
        export_results(out)
        for name in EXPORTS:
            assert (out / name).read_bytes() == (serial_reference / name).read_bytes(), name
        orders.append(executor.order)
    assert orders[0] != orders[1]  # two different orders, the same tables
    assert sorted(orders[0]) == sorted(r.key for r in plan.runs)
