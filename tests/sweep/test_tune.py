"""``simnet tune``: parsing, the selection rule, resuming, the result file and the CLI."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml

from simnet.cli import main
from simnet.errors import InputError
from simnet.sweep.executors import Executor, TaskSpec
from simnet.tune import (
    Setting,
    choose,
    load_tuned,
    parse_param,
    parse_seeds,
    run_tuning,
    tune_sweep,
    write_tune_sweep,
)
from tests.sweep.conftest import QUICKSTART, write


class _MetricExecutor(Executor):
    """Returns a made-up metric computed from each run's scenario, without simulating."""

    description = "fake"

    def __init__(self) -> None:
        self.pending: list[TaskSpec] = []
        self.ran: list[str] = []

    def submit(self, spec: TaskSpec) -> None:
        self.pending.append(spec)

    def completed(self) -> Iterator[tuple[TaskSpec, dict[str, Any]]]:
        while self.pending:
            spec = self.pending.pop(0)
            scenario = yaml.safe_load(spec.scenario_yaml)
            self.ran.append(spec.key)
            fusion = scenario["fusion"]
            # peaks at threshold 0.4 and period 5; the seed adds a small offset
            score = (
                0.8 - abs(fusion["match_threshold"] - 0.4) - 0.01 * (fusion["period_frames"] != 5)
            )
            score += 0.001 * scenario["seed"]
            metrics = {"multicam_online_idf1": score, "bytes_per_node_s": 1.0}
            yield spec, {"key": spec.key, "status": "ok", "error": "", "metrics": metrics,
                         "wall_time_s": 0.0, "worker": "fake"}  # fmt: skip


PARAMS = {"fusion.match_threshold": [0.3, 0.4, 0.5], "fusion.period_frames": [5, 10]}


def _plan(tmp_path: Path, params: dict[str, list[Any]] = PARAMS) -> Any:
    data = tune_sweep(QUICKSTART, "orientation", params, [1, 2], "tune_test", ["duration=2"])
    assert data["set"] == {"duration": 2, "fusion.policy": "orientation"}
    return write_tune_sweep(data, tmp_path / "t.sweep.yaml")


def test_parse_param_and_seeds() -> None:
    assert parse_param("fusion.match_threshold=0.3,0.4, 0.5") == (
        "fusion.match_threshold", [0.3, 0.4, 0.5]
    )  # fmt: skip
    assert parse_param("fusion.bin_distance=[weighted, min]") == (
        "fusion.bin_distance", ["weighted", "min"]
    )  # fmt: skip
    assert parse_seeds("1-5") == [1, 2, 3, 4, 5]
    assert parse_seeds("3,1,7") == [3, 1, 7]
    assert parse_seeds("4") == [4]
    for bad, message in [
        ("fusion.match_threshold", "expected key.path=v1,v2"),
        ("fusion.match_threshold=0.3,0.3", "repeated"),
        ("fusion.policy=mean,orientation", "set by --policy"),
        ("fusion..x=1", "--param fusion..x"),
    ]:
        with pytest.raises(InputError, match=message):
            parse_param(bad)
    for bad in ("5-1", "a-b", "1,1", "-3"):
        with pytest.raises(InputError, match="--seeds"):
            parse_seeds(bad)


def test_ties_go_to_the_first_setting_and_nan_is_never_chosen() -> None:
    def s(mean: float | None) -> Setting:
        return Setting(params={}, mean=mean, n=0 if mean is None else 2, runs=2)

    assert choose([s(0.5), s(0.7), s(0.7), s(0.6)]) == 1
    assert choose([s(None), s(0.1)]) == 1
    assert choose([s(None), s(None)]) == -1


def test_picks_the_known_best_setting_and_records_every_mean(tmp_path: Path) -> None:
    plan = _plan(tmp_path)
    assert len(plan.runs) == 12 and plan.axes == list(PARAMS)
    ex = _MetricExecutor()
    result = run_tuning(plan, PARAMS, "multicam_online_idf1", tmp_path / "t.sweep", ex,
                        policy="orientation", seeds=[1, 2])  # fmt: skip
    assert result.params == {"fusion.match_threshold": 0.4, "fusion.period_frames": 5}
    assert [s.params for s in result.settings][:2] == [
        {"fusion.match_threshold": 0.3, "fusion.period_frames": 5},
        {"fusion.match_threshold": 0.3, "fusion.period_frames": 10},
    ]  # grid order, last key fastest
    means = [s.mean for s in result.settings]
    # setting (0.3, 10): 0.8 - 0.1 - 0.01, plus the mean seed offset 0.0015
    assert means[1] == pytest.approx(0.6915, abs=1e-12)
    assert all(s.n == 2 and s.runs == 2 for s in result.settings)
    assert result.overrides() == [
        "fusion.policy=orientation", "fusion.match_threshold=0.4", "fusion.period_frames=5"
    ]  # fmt: skip
    # resuming: every run is recorded, nothing runs again, the same choice comes out
    again = _MetricExecutor()
    same = run_tuning(plan, PARAMS, "multicam_online_idf1", tmp_path / "t.sweep", again,
                      policy="orientation", seeds=[1, 2])  # fmt: skip
    assert again.ran == [] and same == result


def test_unknown_metric_names_close_ones(tmp_path: Path) -> None:
    plan = _plan(tmp_path, {"fusion.match_threshold": [0.3, 0.4]})
    with pytest.raises(InputError, match="did you mean multicam_online_idf1"):
        run_tuning(plan, {"fusion.match_threshold": [0.3, 0.4]}, "multicam_online_idf", tmp_path /
                   "s", _MetricExecutor(), policy="orientation", seeds=[1, 2])  # fmt: skip


def test_sweep_source_keeps_its_axes_and_refuses_a_swept_policy(tmp_path: Path) -> None:
    sweep = write(tmp_path / "loss.yaml", f"base: {QUICKSTART}\nset: {{duration: 2}}\n"
                  "grid:\n  network.link.loss.p: [0.0, 0.2]\nseeds: 3\n")  # fmt: skip
    data = tune_sweep(sweep, "mean", {"fusion.match_threshold": [0.3, 0.4]}, [5], "x")
    assert data["grid"] == {"network.link.loss.p": [0.0, 0.2], "fusion.match_threshold": [0.3, 0.4]}
    assert data["set"] == {"duration": 2, "fusion.policy": "mean"} and data["seeds"] == [5]
    plan = write_tune_sweep(data, tmp_path / "gen" / "x.sweep.yaml")
    assert plan.axes == ["network.link.loss.p", "fusion.match_threshold"]
    assert [(r.params["fusion.match_threshold"], r.seed) for r in plan.runs] == [
        (0.3, 5),
        (0.4, 5),
    ] * 2
    assert {r.scenario.fusion.policy for r in plan.runs} == {"mean"}
    bad = write(tmp_path / "p.yaml", f"base: {QUICKSTART}\ngrid:\n  fusion.policy: [mean]\n")
    with pytest.raises(InputError, match=r"--policy: 'fusion\.policy' is already swept"):
        tune_sweep(bad, "mean", {"fusion.match_threshold": [0.3]}, [1], "x")
    with pytest.raises(InputError, match=r"--set fusion\.match_threshold: overlaps --param"):
        tune_sweep(sweep, "mean", {"fusion.match_threshold": [0.3]}, [1], "x",
                   ["fusion.match_threshold=0.2"])  # fmt: skip


def test_result_file_round_trip_and_bad_file(tmp_path: Path) -> None:
    from simnet.tune import TunedParams, tuned_text

    result = TunedParams(policy="mean", params={"fusion.match_threshold": 0.4},
                         metric="multicam_idf1", seeds=[1, 2])  # fmt: skip
    path = write(tmp_path / "t.yaml", tuned_text(result))
    assert load_tuned(path) == result
    write(path, "policy: mean\nparams: {}\nmetric: m\nseeds: [1]\ncolour: red\n")
    with pytest.raises(InputError) as info:
        load_tuned(path)
    assert info.value.one_line() == "t.yaml:5: colour: unknown key (did you mean 'source'?)"


def test_cli_errors_are_one_line_exit_2(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    base = ["tune", str(QUICKSTART), "--policy", "mean", "--seeds", "1-2"]
    cases = [
        (["--param", "fusion.match_threshold=0.3", "--out", str(tmp_path / "a.txt")], ".yaml"),
        (["--param", "fusion.match_thresh=0.3", "--out", str(tmp_path / "a.yaml")],
         "match_thresh"),
        (["--param", "fusion.match_threshold=0.3", "--out", str(tmp_path)], "--out"),
        (["--param", "fusion.match_threshold=0.3,abc", "--out", str(tmp_path / "n" / "b.yaml")],
         "match_threshold"),
        (["--param", "fusion.match_threshold=0.3", "--metric", "x", "--out",
          str(tmp_path / "c.yaml"), "--set", "fusion.match_threshold=1"], "overlaps --param"),
    ]  # fmt: skip
    for extra, needle in cases:
        assert main([*base, *extra]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and needle in err, err
    assert list(tmp_path.iterdir()) == []  # bad input wrote nothing
    mine = write(tmp_path / "d.sweep.yaml", "name: mine\n")
    args = [*base, "--param", "fusion.match_threshold=0.3", "--out", str(tmp_path / "d.yaml")]
    assert main(args) == 2
    assert "not written by simnet tune" in capsys.readouterr().err
    assert mine.read_text() == "name: mine\n"


def test_cli_end_to_end_on_a_tiny_scenario(tmp_path: Path) -> None:
    out = tmp_path / "tuned" / "mean.yaml"
    args = ["tune", str(QUICKSTART), "--policy", "mean", "--param",
            "fusion.match_threshold=0.2,0.6", "--seeds", "1", "--set", "duration=1",
            "--set", "world.n_walkers=4", "--out", str(out), "--workers", "0", "-q"]  # fmt: skip
    assert main(args) == 0
    tuned = load_tuned(out)
    assert tuned.policy == "mean" and tuned.seeds == [1]
    assert tuned.set == ["duration=1", "world.n_walkers=4"]
    assert [s.runs for s in tuned.settings] == [1, 1]
    best = max(s.mean for s in tuned.settings if s.mean is not None)
    first_best = next(s for s in tuned.settings if s.mean == best)
    assert tuned.params == first_best.params
    assert (tmp_path / "tuned" / "mean.sweep" / "results.sqlite").is_file()
    assert main(args) == 2  # the result file exists: --overwrite needed
    assert main([*args, "--overwrite"]) == 0 and load_tuned(out) == tuned
