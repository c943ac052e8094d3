"""Accuracy on real MOT15 sequences (public detections, calibrated appearance, IoU 0.5)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.trackers.mot15_runs import score

PAPER_SEQUENCES = ("PETS09-S2L1", "Venice-2", "ADL-Rundle-8")


@pytest.mark.parametrize(
    ("sequence", "reference_mota"), [("TUD-Stadtmitte", 71.7), ("PETS09-S2L1", 61.9)]
)
def test_sort_matches_reference_sort(mot15: Path, sequence: str, reference_mota: float) -> None:
    # Reference: the original SORT code on these detections (max_age 1, min_hits 3, IoU 0.3).
    m = score(mot15, sequence, "sort")
    assert abs(100 * m["MOTA"] - reference_mota) <= 3.0


@pytest.mark.parametrize("sequence", PAPER_SEQUENCES)
def test_pos_ori_beats_sort_idf1(mot15: Path, sequence: str) -> None:
    assert score(mot15, sequence, "pos-ori")["IDF1"] > score(mot15, sequence, "sort")["IDF1"]


@pytest.mark.slow
def test_preset_ordering_on_two_of_three(mot15: Path) -> None:
    # The paper's ordering, per sequence: reid-mean < reid-ori, pos-mean <= pos-ori, and both
    # position variants above both appearance-only ones. IDF1 is averaged over 5 tracker seeds
    # (the particle filter's own randomness moves single runs by up to ±7 points).
    kept = 0
    for seq in PAPER_SEQUENCES:
        idf1 = {
            p: np.mean([score(mot15, seq, p, seed=s)["IDF1"] for s in range(5)])
            for p in ("reid-mean", "reid-ori", "pos-mean", "pos-ori")
        }
        kept += (
            idf1["reid-mean"] < idf1["reid-ori"]
            and idf1["pos-mean"] <= idf1["pos-ori"]
            and min(idf1["pos-mean"], idf1["pos-ori"]) > max(idf1["reid-mean"], idf1["reid-ori"])
        )
    assert kept >= 2
