"""Keypoints: S2T sign and magnitude by heading relative to the camera."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.platform import Pose
from simnet.sensing.camera import Intrinsics
from simnet.sensing.keypoints import (
    HIP_HALF,
    HIP_Z,
    SHOULDER_HALF,
    SHOULDER_Z,
    KeypointParams,
    keypoint_confidence,
    projected_keypoints,
    synth_keypoints,
)
from trackers.orientation import s2t_ratio

EXACT = KeypointParams(conf_jitter=0.0, p_missing=0.0, pixel_noise=0.0)


def expected_s2t(rel: float, aspect: float) -> float:
    """Equal-weight S2T of the body frame in a box of width/height ``aspect``."""
    p_w = (2 * SHOULDER_HALF + 2 * HIP_HALF) / 2 * np.cos(rel) * aspect
    p_h = SHOULDER_Z - HIP_Z
    return p_w / p_h


@pytest.mark.parametrize(("deg", "sign"), [(0, 1), (90, 0), (180, -1), (270, 0)])
def test_s2t_sign_and_magnitude(deg: int, sign: int) -> None:
    rel = np.radians(deg)
    box = np.array([[100.0, 50.0, 41.0, 100.0]])
    kp = synth_keypoints(box, np.array([rel]), np.ones(1), np.random.default_rng(0), EXACT)
    r = s2t_ratio(kp)[0]
    if sign == 0:
        assert abs(r) < 1e-9
    else:
        # side confidences are equal at 0 and 180 deg, so the ratio is the geometric one
        assert np.sign(r) == sign
        assert r == pytest.approx(expected_s2t(rel, 0.41), rel=1e-9)
        assert abs(r) == pytest.approx(0.65 * 0.41 / 0.30, rel=1e-9)


def test_s2t_sign_survives_default_noise() -> None:
    rng = np.random.default_rng(1)
    n = 2000
    boxes = np.tile([100.0, 50.0, 41.0, 100.0], (n, 1))
    for rel, sign in ((0.0, 1), (np.pi, -1)):
        r = s2t_ratio(synth_keypoints(boxes, np.full(n, rel), np.ones(n), rng))
        assert (np.sign(r[np.isfinite(r)]) == sign).mean() > 0.97


def test_confidence_falls_with_occlusion_and_side_views() -> None:
    rng = np.random.default_rng(0)
    p = KeypointParams(conf_jitter=0.0, p_missing=0.0)
    c = keypoint_confidence(np.array([0.0, 0.0, np.pi / 2]), np.array([1.0, 0.5, 1.0]), rng, p)
    np.testing.assert_allclose(c[0], 0.9)
    np.testing.assert_allclose(c[1], 0.45)
    # rel = +90 deg: the right side is turned away from the camera
    np.testing.assert_allclose(c[2], [0.9 * 0.3, 0.9 * 0.8, 0.9 * 0.3, 0.9 * 0.8])


def test_missing_keypoints_have_zero_confidence_and_coordinates() -> None:
    rng = np.random.default_rng(0)
    p = KeypointParams(p_missing=0.3)
    kp = synth_keypoints(
        np.tile([10.0, 10.0, 20.0, 50.0], (3000, 1)), np.zeros(3000), np.ones(3000), rng, p
    )
    missing = kp[:, :, 2] == 0
    assert abs(missing.mean() - 0.3) < 0.02
    assert (kp[missing][:, :2] == 0).all()
    assert (synth_keypoints(np.zeros((1, 4)), np.zeros(1), np.zeros(1), rng)[..., 2] == 0).all()


@pytest.mark.parametrize(("heading", "sign"), [(0.0, 1), (np.pi, -1)])
def test_projected_keypoints_through_a_real_camera(heading: float, sign: int) -> None:
    """Camera looking along +x from above: a person heading +x faces away (S2T > 0)."""
    pose = Pose(0.0, 0.0, 6.0, 0.0, np.radians(-30), 0.0)
    intr = Intrinsics.from_fov(640, 480, np.radians(70))
    xy = np.array([[10.0, 0.5]])
    kp = projected_keypoints(
        xy,
        np.array([heading]),
        np.array([1.75]),
        np.array([0.5]),
        np.array([heading]),
        np.ones(1),
        np.array([100.0]),
        pose,
        intr,
        np.random.default_rng(0),
        EXACT,
    )
    assert np.sign(s2t_ratio(kp)[0]) == sign
