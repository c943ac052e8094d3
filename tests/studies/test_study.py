"""``simnet study paper --quick`` end to end: every table and figure of the report."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from simnet.cli_study import study_app
from simnet.fusion.config import POLICIES
from simnet.study import (
    MULTICAM_TRACKERS,
    PRESETS,
    SEQUENCES,
    SPATIAL_SCORES,
    multicam_summary,
    table1_runs,
)


@pytest.mark.slow  # ~2-6 min on 2 cores: every Table I and Table II run of the quick study
def test_study_paper_quick_writes_every_table_and_figure(data_root: Path, tmp_path: Path) -> None:
    out = tmp_path / "study"
    result = CliRunner().invoke(
        study_app, ["paper", "--out", str(out), "--quick", "--seeds", "2", "--data", str(data_root)]
    )
    assert result.exit_code == 0, result.output
    report = (out / "report.md").read_text(encoding="utf-8")
    for heading in ("## Re-ID", "## Single camera (paper Table I)", "## Multi camera"):
        assert heading in report
    for figure in ("reid_rank1.png", "bandwidth_walkway3.png", "bandwidth_campus.png"):
        assert f"]({figure})" in report
        assert (out / figure).stat().st_size > 1000
    single = pd.read_csv(out / "single_camera.csv")
    # both spatial scores; PETS09-S2L1 also with real appearance and its synthetic twin
    assert len(table1_runs()) == len(SEQUENCES) + 2
    assert len(single) == len(table1_runs()) * len(SPATIAL_SCORES) * len(PRESETS) * 2
    assert set(single["seed"]) == {1, 2}
    assert set(single["tracker"]) == set(PRESETS.values())
    assert set(single["spatial"]) == {"paper", "gaussian"}
    pets_looks = set(single[single["sequence"] == "PETS09-S2L1"]["appearance"])
    assert pets_looks == {"synthetic pets-cnn", "real colour-hist", "synthetic colour-hist"}
    assert "| PETS09-S2L1, real colour-hist, paper |" in report
    # Table I cells: eight slash-separated numbers per sequence and preset (the first
    # table is the synthetic looks with the presets' paper spatial score)
    row = next(line for line in report.splitlines() if line.startswith("| PETS09-S2L1 |"))
    cells = [c.strip() for c in row.strip("|").split("|")][1:]
    cells_order = list(PRESETS.values())
    assert len(cells) == 4 and all(len(c.split("/")) == 8 for c in cells)
    multi = pd.read_csv(out / "multi_camera.csv")
    image_plane = [p for p in POLICIES if p != "positions"]
    assert len(multi) == 2 * len(MULTICAM_TRACKERS) * len(image_plane) * 2
    assert set(multi["tracker"]) == set(MULTICAM_TRACKERS.values())
    assert multi["IDF1_online"].between(0, 1).all()
    # the report's numbers are the seed means of the CSV rows
    pets = single[
        (single["sequence"] == "PETS09-S2L1")
        & (single["appearance"] == "synthetic pets-cnn")
        & (single["spatial"] == "paper")
        & (single["tracker"] == cells_order[0])
    ]
    assert cells[0].split("/")[0] == f"{100 * pets['IDF1'].mean():.1f}"
    sort = multi[multi["tracker"] == "SORT"]
    bytes_by_policy = sort.groupby("policy")["bytes_per_node_s"].mean()
    assert bytes_by_policy["none"] == 0.0
    # a mean gallery is one vector per track, a full one up to 200: it must cost less
    assert 0 < bytes_by_policy["mean"] < bytes_by_policy["full"]
    reid = pd.read_csv(out / "reid.csv")
    assert set(reid["sequence"]) == set(SEQUENCES)
    assert set(reid["seed"]) == {1, 2}
    sizes = reid[reid["seed"] == 1].set_index(["sequence", "representation"])["gallery_size"]
    for seq in SEQUENCES:
        # mean: one bin per identity; full: every gallery crop
        assert sizes[(seq, "mean")] < sizes[(seq, "orientation-2")] <= sizes[(seq, "full")]
        assert reid[reid["sequence"] == seq]["rank1"].between(0, 1).all()


def test_study_paper_without_data_is_an_input_error(tmp_path: Path) -> None:
    result = CliRunner().invoke(
        study_app, ["paper", "--out", str(tmp_path), "--data", str(tmp_path)]
    )
    assert result.exit_code == 2
    assert "no mot15/" in result.output


def test_multicam_summary_bounded_intervals_and_counts() -> None:
    rows = [{"scenario": "w", "tracker": "SORT", "policy": "mean", "seed": s, "IDF1": v,
             "IDF1_online": v - 0.1, "IDP": 1.0, "IDR": v, "bytes_per_node_s": 10.0 * s,
             "agreement_s": float(s)} for s, v in [(1, 0.99), (2, 0.97), (3, 0.995)]]  # fmt: skip
    table = multicam_summary(pd.DataFrame(rows))
    assert len(table) == 1
    row = table.iloc[0]
    assert row["seeds"] == 3 and row["bytes_per_node_s"] == 20.0
    mean, lo, hi = (float(x) for x in row["IDF1 final"].replace("[", "").replace(",", "")
                    .replace("]", "").split())  # fmt: skip
    assert mean == 98.5 and lo < mean < hi <= 100.0  # a symmetric t-interval would pass 100
    assert row["IDP"].startswith("100.0 [")  # every seed at 1: clipped, never above 100
    # seconds: the t-interval 2 ± 4.303 · 1 / √3 = [-0.48, 4.48], cut at zero
    assert row["agreement s"] == "2.0 [0.0, 4.5]"
