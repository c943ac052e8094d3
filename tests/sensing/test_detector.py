"""Detector statistics: miss and clutter rates within binomial/Poisson tolerance."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.sensing.detector import (
    DetectorParams,
    clutter_boxes,
    detection_probability,
    noisy_boxes,
    run_detector,
)

IMAGE = (640, 480)


def test_detection_probability_ramps() -> None:
    p = DetectorParams(
        p_detect=0.8, min_visibility=0.2, full_visibility=0.6, min_height=10.0, full_height=30.0
    )
    vis = np.array([0.0, 0.19, 0.4, 0.6, 1.0, 1.0, 1.0, 1.0])
    h = np.array([100.0, 100.0, 100.0, 100.0, 100.0, 9.0, 20.0, 30.0])
    np.testing.assert_allclose(
        detection_probability(vis, h, p), [0, 0, 0.4, 0.8, 0.8, 0, 0.4, 0.8], atol=1e-12
    )


def test_miss_rate_is_binomial() -> None:
    p = DetectorParams(p_detect=0.8, clutter_rate=0.0, box_noise=0.0)
    rng = np.random.default_rng(11)
    boxes = np.tile([100.0, 100.0, 40.0, 100.0], (20, 1))
    n_frames = 1000
    hits = sum(len(run_detector(boxes, np.ones(20), p, IMAGE, rng).scores) for _ in range(n_frames))
    trials = 20 * n_frames
    sigma = np.sqrt(trials * 0.8 * 0.2)
    assert abs(hits - 0.8 * trials) < 4 * sigma


def test_clutter_count_is_poisson() -> None:
    p = DetectorParams(clutter_rate=2.5)
    rng = np.random.default_rng(5)
    counts = np.array([len(clutter_boxes(p, IMAGE, rng)) for _ in range(4000)])
    assert abs(counts.mean() - 2.5) < 4 * np.sqrt(2.5 / len(counts))
    assert counts.var() == pytest.approx(2.5, rel=0.1)  # Poisson: variance = mean


def test_clutter_boxes_are_inside_the_image_with_pedestrian_shapes() -> None:
    p = DetectorParams(clutter_rate=50.0)
    b = clutter_boxes(p, IMAGE, np.random.default_rng(2))
    assert (b[:, 0] >= 0).all() and (b[:, 1] >= 0).all()
    assert (b[:, 0] + b[:, 2] <= IMAGE[0] + 1e-9).all()
    assert (b[:, 1] + b[:, 3] <= IMAGE[1] + 1e-9).all()
    assert 0.3 < np.median(b[:, 2] / b[:, 3]) < 0.55


def test_box_noise_is_proportional_to_size() -> None:
    p = DetectorParams(box_noise=0.05)
    rng = np.random.default_rng(4)
    boxes = np.tile([200.0, 100.0, 40.0, 100.0], (20000, 1))
    out = noisy_boxes(boxes, p, IMAGE, rng)
    cx = out[:, 0] + out[:, 2] / 2 - 220.0
    cy = out[:, 1] + out[:, 3] / 2 - 150.0
    assert cx.std() == pytest.approx(0.05 * 40, rel=0.05)
    assert cy.std() == pytest.approx(0.05 * 100, rel=0.05)
    assert np.log(out[:, 3] / 100).std() == pytest.approx(0.05, rel=0.05)


def test_scores_separate_truth_from_clutter_imperfectly() -> None:
    p = DetectorParams(p_detect=1.0, clutter_rate=5.0)
    rng = np.random.default_rng(8)
    true, false = [], []
    for _ in range(400):
        out = run_detector(np.tile([100.0, 100.0, 40.0, 100.0], (5, 1)), np.ones(5), p, IMAGE, rng)
        true.extend(out.scores[out.source >= 0])
        false.extend(out.scores[out.source < 0])
    t, f = np.array(true), np.array(false)
    auc = (t[:, None] > f[None, :]).mean()
    assert 0.85 < auc < 0.995
    assert ((t > 0) & (t < 1)).all() and ((f > 0) & (f < 1)).all()


def test_frame_drops() -> None:
    p = DetectorParams(p_detect=1.0, p_frame_drop=0.3, clutter_rate=0.0)
    rng = np.random.default_rng(9)
    box = np.array([[100.0, 100.0, 40.0, 100.0]])
    empty = sum(len(run_detector(box, np.ones(1), p, IMAGE, rng).scores) == 0 for _ in range(3000))
    assert abs(empty - 900) < 4 * np.sqrt(3000 * 0.3 * 0.7)
