"""The pruned same-frame pair search of `align_sequence` and `covered_rows` vs brute force."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import linear_sum_assignment

from analysis.agreement import covered_rows
from analysis.frames import align_sequence
from analysis.iou import iou_matrix


def _rows(rng: np.random.Generator, n: int, frames: int, grid: bool) -> np.ndarray:
    r = np.zeros((n, 10))
    r[:, 0] = rng.integers(1, frames + 1, n)
    r[:, 1] = np.arange(n)
    r[:, 2:4] = np.round(rng.uniform(0, 20, (n, 2))) if grid else rng.uniform(-50, 200, (n, 2))
    r[:, 4:6] = rng.choice([0.0, 1.0, 5.0, 10.0], (n, 2)) if grid else rng.uniform(0, 60, (n, 2))
    return r


def _brute_pairs(gt: np.ndarray, res: np.ndarray) -> list[tuple[int, int, float]]:
    """Every same-frame pair with IoU > 0, rows in frame-sorted order, row-major."""
    gt = gt[np.argsort(gt[:, 0], kind="stable")]
    res = res[np.argsort(res[:, 0], kind="stable")]
    m = iou_matrix(gt[:, 2:6], res[:, 2:6])
    same = gt[:, 0][:, None] == res[:, 0][None, :]
    g, r = np.nonzero(same & (m > 0))
    return list(zip(g.tolist(), r.tolist(), m[g, r].tolist(), strict=True))


@pytest.mark.parametrize("grid", [False, True])
def test_pairs_equal_brute_force(grid: bool) -> None:
    rng = np.random.default_rng(5 + grid)
    for _ in range(60):
        frames = int(rng.integers(1, 5))
        gt = _rows(rng, int(rng.integers(0, 25)), frames, grid)
        res = _rows(rng, int(rng.integers(0, 25)), frames, grid)
        seq = align_sequence(gt, res, allow_duplicate_res_ids=True)
        got = list(
            zip(seq.pair_gt.tolist(), seq.pair_res.tolist(), seq.pair_iou.tolist(), strict=True)
        )
        assert got == _brute_pairs(gt, res)


def _brute_covered(truth: pd.DataFrame, tracks: pd.DataFrame) -> list[tuple]:
    """Per (camera, frame) Hungarian on IoU >= 0.5, as the definition states."""
    out = []
    box = ["left", "top", "width", "height"]
    for (cam, frame), gt in truth.groupby(["camera", "frame"], sort=True):
        hyp = tracks[(tracks["camera"] == cam) & (tracks["frame"] == frame)]
        if len(hyp) == 0:
            continue
        m = iou_matrix(gt[box].to_numpy(), hyp[box].to_numpy())
        r, c = linear_sum_assignment(np.where(m >= 0.5, m, 0.0), maximize=True)
        for i, j in zip(r.tolist(), c.tolist(), strict=True):
            if m[i, j] >= 0.5:
                out.append((cam, frame, int(gt["person_id"].iloc[i]), int(hyp["track_id"].iloc[j])))
    return out


def test_covered_rows_equal_per_frame_hungarian() -> None:
    rng = np.random.default_rng(11)
    n, k = 400, 380
    truth = pd.DataFrame(
        {
            "camera": rng.choice(["b", "a", "c"], n),
            "frame": rng.integers(1, 30, n),
            "time": 0.0,
            "person_id": np.arange(n),
            "left": rng.uniform(0, 100, n),
            "top": rng.uniform(0, 50, n),
            "width": rng.uniform(5, 30, n),
            "height": rng.uniform(10, 60, n),
        }
    )
    pick = rng.integers(0, n, k)
    jitter = rng.normal(0, 3, (k, 4))
    tracks = pd.DataFrame(
        {
            "camera": truth["camera"].to_numpy()[pick],
            "frame": truth["frame"].to_numpy()[pick],
            "time": truth["frame"].to_numpy()[pick] / 10.0,
            "track_id": np.arange(k),
            "global_id": np.arange(k),
            "final_global_id": np.arange(k),
            **{
                c: truth[c].to_numpy()[pick] + jitter[:, i]
                for i, c in enumerate(["left", "top", "width", "height"])
            },
        }
    )
    cov = covered_rows(truth, tracks)
    got = list(
        zip(
            cov["camera"].tolist(),
            cov["frame"].tolist(),
            cov["person_id"].tolist(),
            cov["track_id"].tolist(),
            strict=True,
        )
    )
    expected = _brute_covered(truth, tracks)
    assert len(expected) > 100
    assert got == expected
