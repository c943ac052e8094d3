"""Multi-camera identity metrics and run-table scoring."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.evaluate import evaluate_sequence
from analysis.multicam import MULTICAM_KEYS, multicam_identity
from analysis.run_metrics import RunOutputError, compute_run_metrics, metrics_from_tables
from tests.analysis.helpers import rows, walker

FRAMES = range(1, 11)


def test_camera_unique_ids_equal_joint_scoring() -> None:
    rng = np.random.default_rng(5)
    gt_a = rows(walker(1, FRAMES, 0) + walker(2, FRAMES, 30))  # overlapping walkers
    gt_b = rows(walker(3, FRAMES, 0) + walker(4, FRAMES, 200))
    res_a, res_b = gt_a.copy(), gt_b.copy()
    for res, base in ((res_a, 10), (res_b, 20)):
        res[:, 2:4] += rng.normal(0, 4, (len(res), 2))
        res[:, 1] += base
        res[res[:, 0] > 6, 1] += 5  # a switch after frame 6
    multi = multicam_identity({"a": gt_a, "b": gt_b}, {"a": res_a, "b": res_b})
    shift = np.array([1000, 0, 0, 0, 0, 0, 0, 0, 0, 0])
    joint = evaluate_sequence(np.vstack([gt_a, gt_b + shift]), np.vstack([res_a, res_b + shift]))
    for key in (
        "IDF1",
        "IDP",
        "IDR",
        "IDTP",
        "IDFP",
        "IDFN",
        "MOTA",
        "MOTP",
        "FP",
        "FN",
        "IDSW",
        "MT",
        "PT",
        "ML",
        "Recall",
        "Precision",
        "GT_IDs",
        "Dets",
        "GT_Dets",
    ):
        assert multi[key] == pytest.approx(joint[key], abs=1e-12), key
    assert multi["Cameras"] == 2 and tuple(multi) == MULTICAM_KEYS


def test_two_global_ids_for_one_person_lower_only_multicam() -> None:
    gt = rows(walker(1, FRAMES, 0))
    res_a = gt.copy()
    res_a[:, 1] = 11
    res_b = gt.copy()
    res_b[:, 1] = 21
    split = multicam_identity({"a": gt, "b": gt}, {"a": res_a, "b": res_b})
    assert (split["IDTP"], split["IDFP"], split["IDFN"]) == (10, 10, 10)
    assert split["IDF1"] == pytest.approx(0.5)
    assert split["MOTA"] == 1.0 and split["IDSW"] == 0 and split["GT_IDs"] == 1
    for res in (res_a, res_b):
        assert evaluate_sequence(gt, res)["IDF1"] == 1.0
    same = multicam_identity({"a": gt, "b": gt}, {"a": res_a, "b": res_a})
    assert same["IDF1"] == 1.0


def test_camera_missing_from_one_side() -> None:
    gt = rows(walker(1, FRAMES, 0))
    out = multicam_identity({"a": gt}, {"a": gt, "b": gt})
    assert (out["FP"], out["FN"], out["IDFP"], out["Cameras"]) == (10, 0, 10, 2)
    assert out["MOTA"] == pytest.approx(0.0)


def _tables() -> tuple[pd.DataFrame, pd.DataFrame]:
    truth, tracks = [], []
    for cam, node in (("cam0", 0), ("cam1", 1)):
        for f, pid, left, top, w, h in walker(1, FRAMES, 10) + walker(2, FRAMES, 300):
            truth.append(
                {
                    "camera": cam,
                    "frame": f,
                    "time": f / 10,
                    "person_id": pid,
                    "left": left,
                    "top": top,
                    "width": w,
                    "height": h,
                    "visibility": 1.0,
                }
            )
            local = pid + 4
            gid = node * 1_000_000 + local if pid == 1 else 77  # person 2 fused
            tracks.append(
                {
                    "camera": cam,
                    "frame": f,
                    "time": f / 10,
                    "track_id": local,
                    "global_id": gid,
                    "left": left,
                    "top": top,
                    "width": w,
                    "height": h,
                }
            )
    return pd.DataFrame(truth), pd.DataFrame(tracks)


def test_metrics_from_tables() -> None:
    truth, tracks = _tables()
    out = metrics_from_tables(truth, tracks)
    assert sorted(out["cameras"]) == ["cam0", "cam1"]
    assert all(m["IDF1"] == 1.0 and m["MOTA"] == 1.0 for m in out["cameras"].values())
    mc = out["multicam"]
    # person 1 has global ids 5 (cam0) and 1000005 (cam1); person 2 has 77 in both
    assert (mc["GT_Dets"], mc["GT_IDs"]) == (40, 2)
    assert mc["IDTP"] == 30 and mc["IDF1"] == pytest.approx(30 / 40)


def test_compute_run_metrics_reads_parquet(tmp_path: Path) -> None:
    truth, tracks = _tables()
    truth.to_parquet(tmp_path / "truth.parquet")
    tracks.to_parquet(tmp_path / "tracks.parquet")
    assert compute_run_metrics(tmp_path) == metrics_from_tables(truth, tracks)


def test_run_errors(tmp_path: Path) -> None:
    truth, tracks = _tables()
    with pytest.raises(RunOutputError, match=r"truth.parquet: file not found"):
        compute_run_metrics(tmp_path)
    with pytest.raises(RunOutputError, match="tracks: missing column"):
        metrics_from_tables(truth, tracks.drop(columns="global_id"))
    dup = pd.concat([tracks, tracks.iloc[:1]])
    with pytest.raises(RunOutputError, match="camera cam0: tracker output: id 5 appears more"):
        metrics_from_tables(truth, dup)


def test_duplicate_global_id_within_a_camera_is_scored() -> None:
    """Two local tracks fused into one global id: both boxes count, pairs count once."""
    gt = rows(walker(1, FRAMES, 0) + walker(2, FRAMES, 300))
    res = gt.copy()
    res[:, 1] = 9  # both people under global id 9
    out = multicam_identity({"a": gt}, {"a": res})
    assert (out["IDTP"], out["IDFP"], out["IDFN"]) == (10, 10, 10)
    assert (out["FP"], out["FN"]) == (0, 0)


def test_mt_pt_ml_count_global_persons_over_cameras() -> None:
    """Coverage is pooled over the cameras that saw a person; MT + PT + ML = GT_IDs."""
    frames = range(1, 11)
    gt_a = rows(walker(1, frames, 0) + walker(2, frames, 200))
    gt_b = rows(walker(1, frames, 0) + walker(3, frames, 200))
    # person 1: 9/10 boxes tracked in a, 0/10 in b -> 9/20 = 45 % overall: PT (per camera
    # it would be MT in a and ML in b); person 2: 10/10 in a -> MT; person 3: 1/10 in b -> ML.
    res_a = gt_a[~((gt_a[:, 1] == 1) & (gt_a[:, 0] == 10))].copy()
    res_b = gt_b[(gt_b[:, 1] == 3) & (gt_b[:, 0] == 1)].copy()
    multi = multicam_identity({"a": gt_a, "b": gt_b}, {"a": res_a, "b": res_b})
    assert (multi["MT"], multi["PT"], multi["ML"]) == (1, 1, 1)
    assert multi["GT_IDs"] == 3
