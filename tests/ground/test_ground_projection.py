"""Back-projection of foot points onto the ground and its propagated covariance."""

from __future__ import annotations

import numpy as np

from simnet.platform import Pose
from simnet.sensing.camera import Intrinsics, project, rotation, to_camera
from trackers.ground_camera import (
    CameraView,
    apply_homography,
    camera_rotation,
    image_motion_homography,
)
from trackers.ground_projection import back_project, ray_ground

INTR = Intrinsics.from_fov(960, 720, np.radians(80))


def _view(pose: Pose, sigma: np.ndarray | None = None) -> CameraView:
    return CameraView(
        pose.position,
        pose.yaw,
        pose.pitch,
        pose.roll,
        INTR.focal,
        INTR.cx,
        INTR.cy,
        INTR.width,
        INTR.height,
        np.zeros(6) if sigma is None else sigma,
    )


POSE = Pose(10.0, -4.0, 18.0, np.radians(30), np.radians(-55), np.radians(3))


def test_rotation_matches_the_simulator_camera() -> None:
    for yaw, pitch, roll in [(0.3, -0.9, 0.1), (-2.0, -0.2, -0.3), (1.0, 0.0, 0.0)]:
        np.testing.assert_allclose(
            camera_rotation(yaw, pitch, roll), rotation(Pose(0, 0, 5, yaw, pitch, roll)), atol=1e-15
        )


def test_round_trip_through_the_forward_projection_is_below_1_cm() -> None:
    rng = np.random.default_rng(0)
    view = _view(POSE)
    fwd = np.array([np.cos(POSE.yaw), np.sin(POSE.yaw)])
    side = np.array([-fwd[1], fwd[0]])
    pts = (
        POSE.position[:2] + rng.uniform(5, 40, (200, 1)) * fwd + rng.uniform(-8, 8, (200, 1)) * side
    )
    world = np.column_stack([pts, np.zeros(len(pts))])
    uv = project(to_camera(world, POSE), INTR)
    inside = (uv[:, 0] > 0) & (uv[:, 0] < 960) & (uv[:, 1] > 0) & (uv[:, 1] < 719)
    assert inside.sum() > 100
    boxes = np.column_stack(
        [uv[:, 0] - 10, uv[:, 1] - 50, np.full(len(uv), 20.0), np.full(len(uv), 50.0)]
    )
    m = back_project(boxes[inside], view, max_range=1e3)
    assert m.valid.all()
    err = np.linalg.norm(m.xy - pts[inside], axis=1)
    assert err.max() < 0.01
    np.testing.assert_allclose(view.project_ground(pts[inside]), uv[inside], atol=1e-9)


def test_covariance_matches_monte_carlo_within_10_percent() -> None:
    """Pixel and pose noise sampled, exact back-projection, sample vs propagated covariance."""
    sigma = np.array([0.3, 0.3, 0.3, np.radians(0.5), np.radians(0.3), np.radians(0.3)])
    view = _view(POSE, sigma)
    box = np.array([[500.0, 300.0, 24.0, 60.0]])
    m = back_project(box, view, foot_sigma_u=0.05, foot_sigma_v=0.06)
    rng = np.random.default_rng(1)
    n = 15000
    uv0 = np.array([512.0, 360.0])
    e = rng.standard_normal((n, 8))
    uv = uv0 + e[:, :2] * [0.05 * 24, 0.06 * 60]
    out = np.empty((n, 2))
    for i in range(n):
        p = POSE.position + e[i, 2:5] * sigma[:3]
        a = np.array([POSE.yaw, POSE.pitch, POSE.roll]) + e[i, 5:] * sigma[3:]
        v = CameraView(p, *a, INTR.focal, INTR.cx, INTR.cy, 960, 720)
        out[i] = ray_ground(uv[i : i + 1], v)[1][0]
    sample = np.cov(out.T)
    prop = m.cov[0]
    np.testing.assert_allclose(np.linalg.eigvalsh(sample), np.linalg.eigvalsh(prop), rtol=0.10)
    np.testing.assert_allclose(out.mean(axis=0), m.xy[0], atol=0.05)


def test_far_points_are_uncertain_along_the_ray() -> None:
    view = _view(Pose(0, 0, 10, 0.0, np.radians(-20), 0.0))
    near = back_project(np.array([[470.0, 600.0, 20, 50]]), view)
    far = back_project(np.array([[470.0, 330.0, 20, 50]]), view)
    assert far.xy[0, 0] > near.xy[0, 0]
    w_near, _ = np.linalg.eigh(near.cov[0])
    w_far, v_far = np.linalg.eigh(far.cov[0])
    assert w_far[1] > 10 * w_near[1]
    assert abs(v_far[0, 1]) > 0.99  # major axis along x, the ray's ground direction


def test_drops_are_counted() -> None:
    view = _view(Pose(0, 0, 10, 0.0, np.radians(-10), 0.0))
    boxes = np.array(
        [
            [470.0, 100.0, 20, 50],  # foot above the horizon: no ground
            [470.0, 330.0, 20, 50],  # ground but beyond 20 m
            [470.0, 680.0, 20, 40],  # bottom on the image edge: truncated
            [470.0, 600.0, 20, 50],  # fine
        ]
    )
    m = back_project(boxes, view, max_range=20.0)
    assert m.valid.tolist() == [False, False, False, True]
    assert m.dropped == {"no_ground": 1, "beyond_range": 1, "truncated": 1}
    assert np.isnan(m.xy[:3]).all() and np.isfinite(m.cov[3]).all()


def test_motion_homography_moves_ground_points_with_the_camera() -> None:
    a = _view(POSE)
    moved = Pose(12.0, -3.0, 18.5, POSE.yaw + 0.05, POSE.pitch, POSE.roll)
    b = _view(moved)
    pts = np.array([[25.0, 5.0], [20.0, 2.0], [30.0, 12.0]])
    H = image_motion_homography(a, b)
    np.testing.assert_allclose(
        apply_homography(H, a.project_ground(pts)), b.project_ground(pts), atol=1e-6
    )


def test_rotation_derivatives_match_central_differences() -> None:
    from trackers.ground_camera import CameraView, camera_rotation

    ang = np.array([0.7, -0.9, 0.2])
    view = CameraView(np.zeros(3), *ang, 500.0, 480.0, 360.0, 960, 720)
    for i in range(3):
        e = np.zeros(3)
        e[i] = 1e-6
        num = (camera_rotation(*(ang + e)) - camera_rotation(*(ang - e))).T / 2e-6
        np.testing.assert_allclose(view.rotation_derivatives[i], num, atol=1e-8)
