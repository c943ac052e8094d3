"""Ground-plane CLEAR MOT / identity with a distance threshold, on hand-built cases."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from analysis.ground_metrics import ground_metrics, ground_sequence_metrics


def test_perfect_tracking_scores_one_and_rmse_is_exact() -> None:
    gt = np.array([[f, p, 10.0 * p, f * 0.1] for f in range(1, 11) for p in (1, 2)])
    res = gt.copy()
    res[:, 1] += 100
    res[:, 2] += 0.3  # every position 0.3 m off
    m = ground_sequence_metrics(gt, res)
    assert (m["IDF1"], m["MOTA"], m["IDSW"], m["FP"], m["FN"]) == (1.0, 1.0, 0, 0, 0)
    assert m["RMSE"] == pytest.approx(0.3)
    assert m["MOTP"] == pytest.approx(0.7)


def test_distance_threshold_and_identity_switch() -> None:
    """Person 1 tracked 0.5 m off for 4 frames, then 1.5 m off (beyond 1 m) for 2 frames;
    person 2's track changes id once at frame 4."""
    gt = np.array([[f, p, 10.0 * p, 0.0] for f in range(1, 7) for p in (1, 2)])
    res = []
    for f in range(1, 7):
        res.append([f, 7, 10.5 if f <= 4 else 11.5, 0.0])
        res.append([f, 8 if f < 4 else 9, 20.0, 0.0])
    m = ground_sequence_metrics(gt, np.array(res))
    assert (m["FN"], m["FP"], m["IDSW"]) == (2, 2, 1)
    assert m["MOTA"] == pytest.approx((10 - 2 - 1) / 12)
    # identity: 7->1 for 4 frames, 9->2 for 3 frames (best), IDTP 7 of 12 gt, 12 res
    assert m["IDTP"] == 7 and m["IDF1"] == pytest.approx(7 / 12)
    assert ground_sequence_metrics(gt, np.array(res), threshold=2.0)["FN"] == 0


def test_multicam_pools_cameras_with_global_ids() -> None:
    truth = pd.DataFrame(
        {
            "camera": ["a", "a", "b", "b"],
            "frame": [1, 2, 1, 2],
            "person_id": [5, 5, 5, 5],
            "x": [1.0, 1.1, 1.0, 1.1],
            "y": [0.0, 0.0, 0.0, 0.0],
        }
    )
    ground = pd.DataFrame(
        {
            "camera": ["a", "a", "b", "b"],
            "frame": [1, 2, 1, 2],
            "track_id": [1, 1, 3, 3],
            "x": [1.2, 1.3, 0.9, 1.0],
            "y": [0.0, 0.0, 0.0, 0.0],
        }
    )
    tracks = ground[["camera", "frame", "track_id"]].assign(final_global_id=[7, 7, 7, 7])
    m = ground_metrics(truth, ground, tracks)
    assert m["multicam"]["IDF1"] == 1.0 and m["cameras"]["a"]["RMSE"] == pytest.approx(0.2)
    split = tracks.assign(final_global_id=[7, 7, 8, 8])
    assert ground_metrics(truth, ground, split)["multicam"]["IDF1"] == pytest.approx(0.5)
