"""``simnet study bandwidth`` end to end on a tiny study: tune, test, report, resume, report
from the store; and the plan's grid arithmetic on the shipped study file."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from simnet.bandwidth_plan import study_plan
from simnet.cli import main
from simnet.cli_study import DEFAULT_STUDY, study_app
from simnet.errors import InputError
from simnet.fusion.config import POLICIES
from simnet.scenario import load_scenario
from simnet.study import multicam_overrides
from simnet.study_bandwidth import load_tuned_file

REPO = Path(__file__).resolve().parents[2]
QUICKSTART = REPO / "scenarios" / "quickstart.yaml"

TINY = f"""\
name: tiny
reference: detections
seeds: [1, 2]
tuning:
  seeds: [7]
  params:
    mean: {{fusion.match_threshold: [0.4, 0.7]}}   # detections: not tuned
axes:
  precision: {{key: fusion.precision, values: [fp16, int8]}}
policies:
  none: []
  mean: []
  detections: [precision]
scenarios:
  plaza:
    file: {QUICKSTART}
    set: {{duration: 1, world.n_walkers: 5}}
quick:
  seeds: [1]
  tuning_seeds: [7]
  axes: {{precision: [int8]}}
"""


def _invoke(*args: str) -> str:
    result = CliRunner().invoke(study_app, ["bandwidth", *args])
    assert result.exit_code == 0, result.output
    return result.output


def test_tiny_study_end_to_end(tmp_path: Path) -> None:
    study = tmp_path / "tiny.yaml"
    study.write_text(TINY, encoding="utf-8")
    out = tmp_path / "study"
    _invoke("--study", str(study), "--out", str(out), "--workers", "0", "--quiet")
    # tuning: one choice per sharing policy, from the two values tried, in the file the
    # test stage read; the test sweeps carry the chosen value
    tuned = yaml.safe_load((out / "tuned.yaml").read_text(encoding="utf-8"))
    assert set(tuned["plaza"]) == {"mean"}
    untuned = yaml.safe_load((out / "test" / "plaza" / "detections.yaml").read_text())
    assert "fusion.match_threshold" not in untuned["set"]
    for policy, params in tuned["plaza"].items():
        assert params["fusion.match_threshold"] in (0.4, 0.7)
        sweep = yaml.safe_load((out / "test" / "plaza" / f"{policy}.yaml").read_text())
        assert sweep["set"]["fusion.match_threshold"] == params["fusion.match_threshold"]
        assert sweep["seeds"] == [1, 2]
        chosen = yaml.safe_load((out / "tune" / "plaza" / f"{policy}.chosen.yaml").read_text())
        assert chosen["seeds"] == [7] and len(chosen["settings"]) == 2
        best = max(s["mean"] for s in chosen["settings"])
        picked = next(s for s in chosen["settings"] if s["params"] == params)
        assert picked["mean"] == best
    results = pd.read_csv(out / "results.csv")
    # none and mean: 1 setting, detections: 2 precisions; 2 seeds each
    assert len(results) == (1 + 1 + 2) * 2
    assert set(results["seed"]) == {1, 2}
    assert (results.loc[results["fusion.policy"] == "none", "bytes_per_node_s"] == 0).all()
    # int8 sends 1 byte per component instead of 2: fewer bytes at the same setting
    det = results[results["fusion.policy"] == "detections"]
    by_precision = det.groupby("fusion.precision")["bytes_per_node_s"].mean()
    assert by_precision["int8"] < by_precision["fp16"]
    reach = pd.read_csv(out / "reach.csv")
    assert set(reach["metric"]) == {"multicam_online_idf1", "multicam_idf1"}
    ref = reach[reach["fusion.policy"] == "detections"]
    # the reference always reaches 95 % of its own best at every seed
    assert (ref["n_reached"] == 2).all() and (ref["n_seeds"] == 2).all()
    own = pd.read_csv(out / "own_setting.csv")
    assert set(own["policy"]) == {"none", "mean", "detections"}
    assert (own["seeds"] == 2).all()  # quickstart's own precision (fp16) is on the grid
    report = (out / "report.md").read_text(encoding="utf-8")
    for heading in ("## Operating points chosen", "## Bytes per node per second to reach 95 %",
                    "## Every policy at the scenario's own setting"):  # fmt: skip
        assert heading in report
    assert "](pareto_plaza.png)" in report
    assert (out / "pareto_plaza.png").stat().st_size > 5000
    record = json.loads((out / "plan.json").read_text())
    assert sum(len(e["keys"]) for e in record["sweeps"].values()) == len(results)
    # the report alone, from the stores (nothing rerun): identical tables
    (out / "report.md").unlink()
    (out / "reach.csv").unlink()
    _invoke("--out", str(out), "--from-store")
    assert (out / "report.md").is_file()
    pd.testing.assert_frame_equal(pd.read_csv(out / "reach.csv"), reach)
    pd.testing.assert_frame_equal(pd.read_csv(out / "results.csv"), results)


def test_shipped_study_plan_counts(tmp_path: Path) -> None:
    plan = study_plan(DEFAULT_STUDY, tmp_path)
    counts = {(j.scenario, j.policy): j.n_runs for j in plan.test}
    # walkway3 sweeps precision: orientation 2 bins x 2 precisions x 2 periods x 5 seeds
    assert counts[("walkway3", "orientation")] == 40
    assert counts[("walkway3", "random")] == 20
    assert counts[("campus", "orientation")] == 20  # int8 only
    assert counts[("walkway3", "none")] == 5
    assert counts[("walkway3", "full")] == 5
    assert ("walkway3", "positions") not in counts
    assert counts[("plaza_overlap", "positions")] == 10
    plaza = next(j for j in plan.test if j.scenario == "plaza_overlap")
    assert plaza.sweep["set"]["duration"] == 60
    if "central" in POLICIES:
        assert counts[("campus", "central")] == 5  # no period: sent every frame
    tune = {(j.scenario, j.policy): j.n_runs for j in plan.tune}
    assert tune[("campus", "mean")] == 5 * 2 and ("campus", "none") not in tune
    assert set(plan.tuning_seeds).isdisjoint(plan.seeds) and len(plan.seeds) >= 5
    expected_ref = "central" if "central" in POLICIES else "detections"
    assert plan.reference == expected_ref
    quick = study_plan(DEFAULT_STUDY, tmp_path, quick=True)
    assert set(quick.scenarios) == {"walkway3", "plaza_overlap"}
    orientation = next(j for j in quick.test if j.policy == "orientation")
    assert orientation.sweep["grid"] == {"fusion.bins": [2, 6], "fusion.precision": ["int8"],
                                         "fusion.period_frames": [50, 200]}  # fmt: skip
    assert "duration" not in orientation.sweep["set"]  # walkway3 keeps its own 240 s
    tune = next(j for j in quick.tune if j.policy == "mean")
    assert tune.tuned == {"fusion.match_threshold": [0.3, 0.75]}  # quick.tuning_params
    plaza = next(j for j in quick.test if j.scenario == "plaza_overlap")
    assert plaza.sweep["set"]["duration"] == 30  # the scenario's quick_set wins
    assert "full" not in {j.policy for j in quick.test}


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (("seeds: [1, 2]", "seeds: [1, 7]"), "disjoint"),
        (("detections: [precision]", "detections: [bins]"), "unknown axis 'bins'"),
        (("  none: []", "  nosuch: []"), "unknown policy"),
    ],
)
def test_bad_study_file(
    tmp_path: Path, edit: tuple[str, str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    study = tmp_path / "bad.yaml"
    study.write_text(TINY.replace(*edit, 1), encoding="utf-8")
    with pytest.raises(InputError, match=message):
        study_plan(study, tmp_path / "out")
    assert main(["study", "bandwidth", "--study", str(study), "--dry-run"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "bad.yaml:" in err and message in err, err


def test_from_store_needs_a_study_folder(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["study", "bandwidth", "--out", str(tmp_path), "--from-store"]) == 2
    assert "not a bandwidth study folder" in capsys.readouterr().err


def test_multicam_runs_use_the_tuned_values(tmp_path: Path) -> None:
    tuned = tmp_path / "tuned.yaml"
    tuned.write_text("walkway3:\n  mean: {fusion.match_threshold: 0.35}\n", encoding="utf-8")
    chosen = load_tuned_file(tuned)["walkway3"]["mean"]
    sets = multicam_overrides("mean", 3, tracker="pos-ori", chosen=chosen)
    assert sets == ["fusion.policy=mean", "seed=3", "fusion.match_threshold=0.35",
                    "tracker.id=pos-ori", "tracker.params={}"]  # fmt: skip
    loaded = load_scenario(REPO / "scenarios" / "walkway3.yaml", sets).scenario
    assert loaded.fusion.match_threshold == 0.35 and loaded.tracker.id == "pos-ori"
    assert multicam_overrides("none", 1) == ["fusion.policy=none", "seed=1"]
    bad = tmp_path / "bad.yaml"
    bad.write_text("walkway3: [mean]\n", encoding="utf-8")
    with pytest.raises(InputError, match=r"bad\.yaml:1"):
        load_tuned_file(bad)


def test_report_tables_on_a_hand_made_table() -> None:
    from simnet.bandwidth_report import (
        _nearest,
        best_setting_table,
        own_setting_table,
        reach_markdown,
    )

    rows = []
    for seed in (1, 2):
        for bins, online, nbytes in ((2, 0.5, 100.0), (6, 0.7, 300.0)):
            rows.append({"scenario": "w", "fusion.policy": "orientation", "fusion.bins": bins,
                         "setting": f"bins={bins}", "seed": seed, "multicam_idf1": online + 0.1,
                         "multicam_online_idf1": online + 0.01 * seed, "bytes_per_node_s": nbytes,
                         "fusion_agreement_time_mean": 2.0 * seed,
                         "fusion_agreement_never": 1.0, "fusion_agreement_pairs": 4.0})  # fmt: skip
    table = pd.DataFrame(rows)
    own = own_setting_table(table, {"w": {"fusion.bins": 6}})
    assert list(own["setting"]) == ["bins=6"] and own["seeds"].iloc[0] == 2
    assert own["agreement s"].iloc[0] == "3.0 [0.0, 15.7]"  # 3 ± 12.706 · 1, cut at zero
    unswept = own_setting_table(table, {"w": {"fusion.bins": 8}})  # own value never swept
    assert list(unswept["setting"]) == ["bins=6"]  # nearest on a log scale: 8/6 < 8/2
    word = own_setting_table(table.assign(p="int8"), {"w": {"p": "fp16", "fusion.bins": 6}})
    assert word["seeds"].iloc[0] == 2  # a word not swept: the first swept value (int8)
    assert _nearest([200, 50], 100) == 50 and _nearest([5, 20], 10) == 5  # ties: the smaller
    assert own["online IDF1"].iloc[0].startswith("71.5 [")  # mean of 0.71 and 0.72
    assert own["B/node/s"].iloc[0] == 300.0 and own["never agreed %"].iloc[0] == 25.0
    best = best_setting_table(table)
    assert list(best["setting"]) == ["bins=6"]
    reach = pd.DataFrame([
        {"metric": "multicam_online_idf1", "scenario": "w", "fusion.policy": "mean",
         "n_seeds": 5, "n_reached": 0, "mean": float("nan"), "lo": float("nan"),
         "hi": float("nan"), "median": float("nan")},
        {"metric": "multicam_idf1", "scenario": "w", "fusion.policy": "mean", "n_seeds": 5,
         "n_reached": 4, "mean": 120.0, "lo": 90.4, "hi": 149.6, "median": 118.0},
    ])  # fmt: skip
    text = reach_markdown(reach).iloc[0]
    assert text["online IDF1"] == "not reached (0/5)"
    assert text["online IDF1 median"] == "not reached"
    assert text["final IDF1"] == "120 [90.4, 150] (4/5)" and text["final IDF1 median"] == "118"
