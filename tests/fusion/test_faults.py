"""Fusion under faults: total loss equals no fusion; a healed partition merges identities."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from simnet.runner import execute
from simnet.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]
WALKWAY = REPO / "scenarios" / "walkway3.yaml"
SHORT = ["duration=120", "fusion.period_frames=50", "fusion.refresh_every=3"]


def _run(tmp: Path, name: str, overrides: list[str]) -> tuple[dict, pd.DataFrame]:
    loaded = load_scenario(WALKWAY, SHORT + overrides)
    _, metrics, folder = execute(loaded, tmp / name)
    return metrics, pd.read_parquet(folder / "tracks.parquet")


@pytest.fixture(scope="module")
def no_fusion(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict, pd.DataFrame]:
    return _run(tmp_path_factory.mktemp("none"), "none", ["fusion.policy=none"])


def test_total_loss_gives_the_no_fusion_result(tmp_path: Path, no_fusion) -> None:
    m_none, t_none = no_fusion
    m, tracks = _run(tmp_path, "lost", ["fusion.policy=orientation", "network.link.loss.p=1.0"])
    pd.testing.assert_frame_equal(tracks, t_none)
    assert m["multicam"]["IDF1"] == m_none["multicam"]["IDF1"]
    assert m["network"]["delivery_ratio"] == 0.0


def test_partition_that_heals_merges_identities(tmp_path: Path, no_fusion) -> None:
    m_none, _ = no_fusion
    groups = "[[cam_a], [cam_b, cam_c]]"
    always, _ = _run(
        tmp_path,
        "always",
        [
            f"network.failures.partitions=[{{at: 0, groups: {groups}}}]",
        ],
    )
    healed, tracks = _run(
        tmp_path,
        "healed",
        [
            f"network.failures.partitions=[{{at: 0, until: 60, groups: {groups}}}]",
        ],
    )
    # while partitioned cam_a shares nothing with b and c; after healing the caches
    # exchanged carry the earlier tracks too, so identities merge across the old cut
    assert healed["multicam"]["IDF1"] > always["multicam"]["IDF1"] > m_none["multicam"]["IDF1"]
    early_a = tracks[(tracks["camera"] == "cam_a") & (tracks["time"] < 60)]
    merged = early_a["final_global_id"] != early_a["global_id"]
    linked_elsewhere = early_a["final_global_id"].isin(
        tracks.loc[tracks["camera"] != "cam_a", "final_global_id"]
    )
    assert (merged | linked_elsewhere).any()
