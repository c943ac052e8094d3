"""Hand-built sequences with exact expected CLEAR, identity and HOTA values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from analysis.evaluate import evaluate_sequence
from analysis.frames import SequenceError
from tests.analysis.helpers import rows, walker

FRAMES = range(1, 11)


def two_walkers() -> np.ndarray:
    return rows(walker(1, FRAMES, 0.0) + walker(2, FRAMES, 300.0))


def test_perfect_tracker() -> None:
    gt = two_walkers()
    res = gt.copy()
    res[:, 1] += 100
    m = evaluate_sequence(gt, res)
    assert (m["MOTA"], m["MOTP"], m["IDF1"], m["IDP"], m["IDR"]) == (1.0, 1.0, 1.0, 1.0, 1.0)
    assert (m["FP"], m["FN"], m["IDSW"], m["Frag"]) == (0, 0, 0, 0)
    assert (m["MT"], m["PT"], m["ML"], m["GT_IDs"], m["Dets"], m["GT_Dets"]) == (2, 0, 0, 2, 20, 20)
    assert (m["HOTA"], m["DetA"], m["AssA"], m["LocA"]) == (1.0, 1.0, 1.0, 1.0)


def test_identity_swap_mid_sequence() -> None:
    gt = two_walkers()
    res = gt.copy()
    late = res[:, 0] > 5
    res[:, 1] = np.where(late, 13 - res[:, 1], res[:, 1] + 10)  # 11/12, then 12/11
    m = evaluate_sequence(gt, res)
    assert m["IDSW"] == 2 and m["Frag"] == 0
    assert m["MOTA"] == pytest.approx(18 / 20)
    assert (m["IDTP"], m["IDFP"], m["IDFN"]) == (10, 10, 10)
    assert m["IDF1"] == pytest.approx(0.5)
    # every TP pair has TPA 5, FNA 5, FPA 5 -> AssA 1/3; detection is perfect
    assert m["DetA"] == 1.0 and m["AssA"] == pytest.approx(1 / 3)
    assert m["HOTA"] == pytest.approx(math.sqrt(1 / 3))


def test_all_miss_empty_tracker() -> None:
    gt = two_walkers()
    m = evaluate_sequence(gt, np.zeros((0, 10)))
    assert (m["FN"], m["FP"], m["IDSW"], m["ML"], m["MT"], m["PT"]) == (20, 0, 0, 2, 0, 0)
    assert (m["MOTA"], m["IDF1"], m["Recall"], m["HOTA"], m["DetA"]) == (0, 0, 0, 0, 0)
    assert m["LocA"] == 1.0  # TrackEval's convention for an empty tracker
    assert (m["IDFN"], m["IDTP"], m["Dets"]) == (20, 0, 0)


def test_all_boxes_wrong_place() -> None:
    gt = two_walkers()
    res = gt.copy()
    res[:, 3] += 500  # no overlap anywhere
    m = evaluate_sequence(gt, res)
    assert (m["FN"], m["FP"], m["IDSW"], m["ML"]) == (20, 20, 0, 2)
    assert m["MOTA"] == pytest.approx(-1.0)
    assert (m["IDTP"], m["IDFP"], m["IDFN"], m["IDF1"]) == (0, 20, 20, 0.0)
    assert m["HOTA"] == 0.0


def test_all_false_positive_empty_gt() -> None:
    res = two_walkers()
    m = evaluate_sequence(np.zeros((0, 10)), res)
    assert (m["FP"], m["FN"], m["IDFP"], m["GT_IDs"], m["GT_Dets"], m["Dets"]) == (
        20,
        0,
        20,
        0,
        0,
        20,
    )
    # TrackEval returns before computing ratios when the ground truth is empty
    assert (m["MOTA"], m["IDF1"], m["HOTA"], m["Precision"]) == (0, 0, 0, 0)


def test_zero_marked_gt_rows_are_ignored() -> None:
    gt = two_walkers()
    gt[gt[:, 1] == 2, 6] = 0  # person 2: not to be considered
    res = gt[gt[:, 1] == 1].copy()
    m = evaluate_sequence(gt, res)
    assert (m["GT_IDs"], m["GT_Dets"], m["FN"], m["MOTA"], m["IDF1"]) == (1, 10, 0, 1.0, 1.0)


def test_tracker_silent_frames_keep_continuity() -> None:
    """Frames without tracker rows are skipped (no Frag, no IDSW), as in TrackEval."""
    gt = rows(walker(1, FRAMES, 0.0))
    res = rows(walker(7, [1, 2, 3, 7, 8, 9, 10], 0.0))
    m = evaluate_sequence(gt, res)
    assert (m["FN"], m["FP"], m["IDSW"], m["Frag"], m["MT"]) == (3, 0, 0, 0, 0)
    assert m["PT"] == 1  # tracked 7 of 10 frames
    assert m["MOTA"] == pytest.approx(0.7)


def test_gap_with_other_boxes_is_a_fragmentation_and_switch() -> None:
    gt = rows(walker(1, FRAMES, 0.0))
    far = [(f, 99, 500.0, 500.0, 10.0, 10.0) for f in (4, 5)]
    res = rows(walker(7, [1, 2, 3], 0.0) + far + walker(8, range(6, 11), 0.0))
    m = evaluate_sequence(gt, res)
    assert (m["FN"], m["FP"], m["IDSW"], m["Frag"]) == (2, 2, 1, 1)
    assert m["MOTA"] == pytest.approx((8 - 2 - 1) / 10)
    assert (m["IDTP"], m["IDFP"], m["IDFN"]) == (5, 5, 5)


def test_empty_frames_and_frame_gaps() -> None:
    gt = rows(walker(1, [1, 2, 50, 51], 0.0))
    res = rows([*walker(3, [1, 2, 50, 51], 0.0), (30, 4, 0.0, 0.0, 5.0, 5.0)])
    m = evaluate_sequence(gt, res)
    assert (m["FP"], m["FN"], m["IDSW"], m["Frag"], m["MT"]) == (1, 0, 0, 0, 1)
    assert m["MOTA"] == pytest.approx(3 / 4)
    assert (m["IDTP"], m["IDFP"]) == (4, 1)


def test_iou_exactly_half_is_a_match() -> None:
    gt = rows([(1, 1, 0.0, 0.0, 10.0, 10.0)])
    res = rows([(1, 5, 0.0, 0.0, 10.0, 5.0)])
    m = evaluate_sequence(gt, res)
    assert (m["FP"], m["FN"], m["IDTP"]) == (0, 0, 1)
    assert m["MOTP"] == 0.5
    strict = evaluate_sequence(gt, res, iou_threshold=0.51)
    assert (strict["FP"], strict["FN"], strict["IDTP"]) == (1, 1, 0)


def test_previous_frame_bonus_keeps_the_track() -> None:
    gt = rows([(1, 1, 0.0, 0.0, 100.0, 100.0), (2, 1, 0.0, 0.0, 100.0, 100.0)])
    res = rows(
        [
            (1, 1, 0.0, 0.0, 100.0, 60.0),  # IoU 0.6
            (2, 1, 0.0, 0.0, 100.0, 55.0),  # IoU 0.55, continues the previous match
            (2, 2, 0.0, 0.0, 100.0, 90.0),  # IoU 0.9, would win without the bonus
        ]
    )
    m = evaluate_sequence(gt, res)
    assert (m["IDSW"], m["FP"], m["FN"]) == (0, 1, 0)
    assert m["MOTP"] == pytest.approx((0.6 + 0.55) / 2)
    assert (m["IDTP"], m["IDFP"], m["IDFN"]) == (2, 1, 0)
    assert m["IDF1"] == pytest.approx(0.8)


def test_mostly_tracked_thresholds() -> None:
    """MT needs > 80 % of frames, PT >= 20 %, else ML."""
    gt = rows(
        walker(1, FRAMES, 0)
        + walker(2, FRAMES, 100)
        + walker(3, FRAMES, 200)
        + walker(4, FRAMES, 300)
    )
    res = rows(
        walker(11, range(1, 9), 0)
        + walker(12, range(1, 10), 100)
        + walker(13, range(1, 3), 200)
        + walker(14, [1], 300)
    )
    m = evaluate_sequence(gt, res)
    assert (m["MT"], m["PT"], m["ML"]) == (1, 2, 1)


def test_duplicate_id_in_a_frame_is_rejected() -> None:
    gt = two_walkers()
    res = rows([(3, 5, 0.0, 0.0, 10.0, 10.0), (3, 5, 50.0, 0.0, 10.0, 10.0)])
    with pytest.raises(SequenceError, match="id 5 appears more than once in frame 3"):
        evaluate_sequence(gt, res)


def test_row_order_does_not_matter() -> None:
    rng = np.random.default_rng(3)
    gt = two_walkers()
    res = gt.copy()
    res[:, 2] += rng.normal(0, 3, len(res))
    res[::7, 1] += 20
    ref = evaluate_sequence(gt, res)
    shuffled = evaluate_sequence(gt[rng.permutation(len(gt))], res[rng.permutation(len(res))])
    for key, value in ref.items():
        assert shuffled[key] == pytest.approx(value, abs=1e-12), key
