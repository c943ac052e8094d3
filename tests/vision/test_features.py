"""``simnet features extract``: a feature per box, keyed by frame and row; reruns hit the cache."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from simnet.errors import InputError


def test_extract_tud_campus_one_feature_per_box_then_cache_hit(
    mot15_dir: Path, tmp_path: Path, capsys, cv2_mod, torch_mod, mediapipe_mod
) -> None:
    from analysis.motio import read_mot_file
    from simnet.cli import main
    from simnet.datasets.features import load_features
    from simnet.vision.cache import read_feature_table

    seq = mot15_dir / "TUD-Campus"
    out = tmp_path / "campus.parquet"
    argv = ["features", "extract", str(seq), "--out", str(out), "--no-pose", "--threads", "1"]
    assert main(argv) == 0
    assert "359 boxes (computed" in capsys.readouterr().out
    gt = read_mot_file(seq / "gt" / "gt.txt")
    table = read_feature_table(out)
    assert len(table) == len(gt) == 359
    np.testing.assert_array_equal(table.row, np.arange(359))
    np.testing.assert_array_equal(table.frame, gt[:, 0].astype(int))
    np.testing.assert_array_equal(table.ids, gt[:, 1].astype(int))
    np.testing.assert_allclose(table.boxes, gt[:, 2:6])
    np.testing.assert_allclose(np.linalg.norm(table.features, axis=1), 1.0, rtol=1e-5)
    assert (table.keypoints == 0).all()  # --no-pose: confidence 0 everywhere
    # the replay sensor's loader reads the same file, row for row
    np.testing.assert_allclose(load_features(out, 359), table.features, rtol=1e-6)

    stamp = os.stat(out).st_mtime_ns
    assert main(argv) == 0
    assert "359 boxes (cache hit)" in capsys.readouterr().out
    assert os.stat(out).st_mtime_ns == stamp

    # the re-ID table of the cached features (no keypoints: no orientation rows)
    assert main(["embedder", "reid", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "full" in printed and "random-2" in printed and "orientation" not in printed


def test_cache_key_depends_on_settings(mot15_dir: Path, cv2_mod) -> None:
    from simnet.vision.embedders.color_hist import ColorHistEmbedder
    from simnet.vision.extract import request_key
    from simnet.vision.pose import PoseEstimator

    seq = mot15_dir / "TUD-Campus"
    base, _ = request_key(seq, "gt", ColorHistEmbedder(), None)
    assert request_key(seq, "gt", ColorHistEmbedder(), None)[0] == base
    assert request_key(seq, "det", ColorHistEmbedder(), None)[0] != base
    assert request_key(seq, "gt", ColorHistEmbedder(stripes=4), None)[0] != base
    assert request_key(seq, "gt", ColorHistEmbedder(), PoseEstimator())[0] != base


def test_feature_table_roundtrip_with_keypoints(tmp_path: Path) -> None:
    from simnet.vision.cache import FeatureTable, read_feature_table, write_feature_table

    rng = np.random.default_rng(0)
    n = 7
    kps = rng.uniform(0, 100, (n, 4, 3))
    kps[2] = 0.0
    table = FeatureTable(
        frame=np.arange(1, n + 1), row=np.arange(n) * 2, ids=-np.ones(n, np.int64),
        boxes=rng.uniform(0, 50, (n, 4)), score=rng.random(n),
        features=rng.standard_normal((n, 5)).astype(np.float32), keypoints=kps,
    )  # fmt: skip
    path = write_feature_table(tmp_path / "t.parquet", table, {"key": "k"})
    back = read_feature_table(path)
    for name in ("frame", "row", "ids", "boxes", "score", "features", "keypoints"):
        np.testing.assert_array_equal(getattr(back, name), getattr(table, name), err_msg=name)
    assert back.meta["key"] == "k" and back.meta["dim"] == 5
    assert np.isnan(back.s2t[2])
    feats, _, present = back.by_row(14)
    assert present.sum() == n and (feats[1] == 0).all()
    np.testing.assert_array_equal(feats[12], table.features[6])


def test_foreign_parquet_is_rejected(tmp_path: Path) -> None:
    import pandas as pd

    from simnet.vision.cache import read_feature_table

    path = tmp_path / "other.parquet"
    pd.DataFrame({"a": [1, 2]}).to_parquet(path)
    with pytest.raises(InputError, match=r"other\.parquet: not a simnet feature file"):
        read_feature_table(path)
