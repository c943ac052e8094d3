"""Box conversions and the IoU matrix against hand-computed values."""

from __future__ import annotations

import numpy as np

from trackers.geometry import (
    cxcywh_to_ltwh,
    iou_matrix,
    ltwh_to_cxcywh,
    ltwh_to_xyxy,
    xyxy_to_ltwh,
)


def test_iou_hand_values() -> None:
    a = np.array([[0.0, 0.0, 10.0, 10.0], [100.0, 100.0, 2.0, 2.0]])
    b = np.array([[5.0, 5.0, 10.0, 10.0], [0.0, 0.0, 10.0, 10.0], [0.0, 0.0, 10.0, 5.0]])
    iou = iou_matrix(a, b)
    assert iou.shape == (2, 3)
    np.testing.assert_allclose(iou[0], [25 / 175, 1.0, 0.5])
    np.testing.assert_array_equal(iou[1], [0.0, 0.0, 0.0])


def test_iou_empty_and_degenerate() -> None:
    assert iou_matrix(np.zeros((0, 4)), np.ones((3, 4))).shape == (0, 3)
    assert iou_matrix(np.ones((2, 4)), np.zeros((0, 4))).shape == (2, 0)
    zero = np.array([[1.0, 1.0, 0.0, 0.0]])
    assert iou_matrix(zero, zero)[0, 0] == 0.0


def test_iou_symmetric_and_bounded() -> None:
    rng = np.random.default_rng(1)
    a = np.c_[rng.uniform(0, 100, (20, 2)), rng.uniform(1, 50, (20, 2))]
    b = np.c_[rng.uniform(0, 100, (15, 2)), rng.uniform(1, 50, (15, 2))]
    iou = iou_matrix(a, b)
    np.testing.assert_allclose(iou, iou_matrix(b, a).T)
    assert (iou >= 0).all() and (iou <= 1).all()
    np.testing.assert_allclose(np.diag(iou_matrix(a, a)), 1.0)


def test_conversions_round_trip() -> None:
    box = np.array([[10.0, 20.0, 30.0, 40.0]])
    np.testing.assert_array_equal(ltwh_to_xyxy(box), [[10, 20, 40, 60]])
    np.testing.assert_array_equal(ltwh_to_cxcywh(box), [[25, 40, 30, 40]])
    np.testing.assert_array_equal(xyxy_to_ltwh(ltwh_to_xyxy(box)), box)
    np.testing.assert_array_equal(cxcywh_to_ltwh(ltwh_to_cxcywh(box)), box)
