"""Pose-estimator errors of the keypoint model, and their fit to a target estimator."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from simnet.sensing.keypoints import KeypointParams, flip_probability, synth_keypoints
from simnet.sensing.keypoints_fit import fit_pose_errors, pose_statistics
from trackers.orientation import s2t_ratio

CLEAN = KeypointParams(conf_jitter=0.0, p_missing=0.0, pixel_noise=0.0)


def _crops(n: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    h = rng.uniform(80, 200, n)
    boxes = np.column_stack([rng.uniform(0, 500, n), rng.uniform(0, 300, n), 0.4 * h, h])
    return boxes, rng.uniform(-np.pi, np.pi, n)


def test_flip_probability_interpolates_front_to_back() -> None:
    p = KeypointParams(flip_front=0.1, flip_back=0.5)
    np.testing.assert_allclose(
        flip_probability(np.array([0.0, np.pi, np.pi / 2]), p), [0.5, 0.1, 0.3]
    )


def test_a_certain_back_view_swap_flips_every_back_view_sign_only() -> None:
    boxes = np.array([[0.0, 0.0, 40.0, 100.0]] * 2)
    rel = np.array([0.0, np.pi])  # back view, front view
    ones = np.ones(2)
    plain = s2t_ratio(synth_keypoints(boxes, rel, ones, np.random.default_rng(0), CLEAN))
    swapped = s2t_ratio(
        synth_keypoints(boxes, rel, ones, np.random.default_rng(0), replace(CLEAN, flip_back=1.0))
    )
    assert plain[0] > 0 > plain[1]
    np.testing.assert_allclose(swapped, [-plain[0], plain[1]])


def test_certain_dropout_leaves_no_pose() -> None:
    boxes, rel = _crops(50, 1)
    kps = synth_keypoints(
        boxes, rel, np.ones(50), np.random.default_rng(0), replace(CLEAN, pose_dropout=1.0)
    )
    assert (kps == 0).all()
    assert np.isnan(s2t_ratio(kps)).all()


def test_error_terms_off_draw_nothing_extra() -> None:
    boxes, rel = _crops(40, 2)
    a = synth_keypoints(boxes, rel, np.ones(40), np.random.default_rng(5))
    b = synth_keypoints(boxes, rel, np.ones(40), np.random.default_rng(5), KeypointParams())
    np.testing.assert_array_equal(a, b)
    assert not KeypointParams().estimator_errors


def test_fit_reproduces_a_target_sign_agreement_within_two_points() -> None:
    boxes, rel = _crops(4000, 3)
    target = KeypointParams(
        flip_front=0.05, flip_back=0.3, pose_dropout=0.1, lateral_noise=0.05, width_scale=0.7
    )
    real = s2t_ratio(
        synth_keypoints(boxes, rel, np.ones(len(rel)), np.random.default_rng(9), target)
    )
    truth = pose_statistics(real, rel)
    assert 0.7 < truth.agreement < 0.85  # a BlazePose-like target (75.6 % measured)
    fit = fit_pose_errors(boxes, rel, real, seed=0)
    assert abs(fit.synthetic.agreement - truth.agreement) < 0.02
    assert abs(fit.synthetic.agreement_back - truth.agreement_back) < 0.03
    assert abs(fit.synthetic.agreement_front - truth.agreement_front) < 0.03
    assert abs(fit.synthetic.defined - truth.defined) < 0.02
    assert abs(fit.params.lateral_noise - 0.05) <= 0.02 and fit.params.width_scale == 0.7
    assert abs(fit.params.flip_back - 0.3) < 0.05 and abs(fit.params.pose_dropout - 0.1) < 0.03
    # the S2T distribution per heading matches too (KS distance per cos bin)
    assert fit.ks.max() < 0.08
