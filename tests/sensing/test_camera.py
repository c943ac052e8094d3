"""Pinhole projection: principal point, 1/distance scaling, behind-camera culling."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.platform import Pose
from simnet.sensing.camera import (
    Intrinsics,
    clip_boxes,
    project,
    project_people,
    rotation,
    to_camera,
)

INTR = Intrinsics.from_fov(640, 480, np.radians(90.0))


def test_focal_from_fov() -> None:
    # hfov 90 deg: tan(45 deg) = 1, so f = half the width
    assert INTR.focal == pytest.approx(320.0)
    assert (INTR.cx, INTR.cy) == (320.0, 240.0)


@pytest.mark.parametrize(
    "pose",
    [
        Pose(0, 0, 1.5, 0.0, 0.0, 0.0),
        Pose(3, -2, 8.0, np.radians(130), np.radians(-35), 0.0),
        Pose(-1, 4, 20.0, np.radians(-60), np.radians(-80), np.radians(25)),
    ],
)
def test_point_on_optical_axis_lands_at_principal_point(pose: Pose) -> None:
    forward = rotation(pose)[2]
    point = pose.position + 7.0 * forward
    uv = project(to_camera(point[None], pose), INTR)[0]
    np.testing.assert_allclose(uv, [INTR.cx, INTR.cy], atol=1e-9)


def test_rotation_is_proper_and_image_axes_point_right_and_down() -> None:
    r = rotation(Pose(0, 0, 2, np.radians(40), np.radians(-25), np.radians(10)))
    np.testing.assert_allclose(r @ r.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(r) == pytest.approx(1.0)
    level = rotation(Pose(0, 0, 2, 0.0, 0.0, 0.0))
    # looking along +x: image right is world -y, image down is world -z
    np.testing.assert_allclose(level, [[0, -1, 0], [0, 0, -1], [1, 0, 0]], atol=1e-12)


def test_roll_turns_image_content() -> None:
    pose = Pose(0, 0, 0, 0.0, 0.0, np.radians(180))
    uv = project(to_camera(np.array([[5.0, -1.0, 0.0]]), pose), INTR)[0]
    assert uv[0] < INTR.cx  # a point right of the axis appears on the left when upside down


def test_box_height_scales_as_inverse_distance() -> None:
    pose = Pose(0, 0, 0.875, 0.0, 0.0, 0.0)  # level camera at mid-body height
    dist = np.array([4.0, 8.0, 16.0])
    xy = np.stack([dist, np.zeros(3)], axis=1)
    thin = project_people(xy, np.full(3, 1.75), np.full(3, 1e-6), pose, INTR)
    np.testing.assert_allclose(thin.boxes[:, 3], INTR.focal * 1.75 / dist, rtol=1e-6)
    wide = project_people(xy, np.full(3, 1.75), np.full(3, 0.5), pose, INTR)
    # a cylinder's near rim is at distance - r: the box height is f H / (d - r)
    np.testing.assert_allclose(wide.boxes[:, 3], INTR.focal * 1.75 / (dist - 0.25), rtol=1e-6)
    np.testing.assert_allclose(wide.boxes[:, 2], INTR.focal * 0.5 / dist, rtol=0.02)


def test_person_behind_or_straddling_the_camera_yields_nothing() -> None:
    pose = Pose(0, 0, 1.7, 0.0, 0.0, 0.0)
    xy = np.array([[-5.0, 0.0], [0.05, 0.0], [5.0, 0.0], [5.0, 100.0]])
    proj = project_people(xy, np.full(4, 1.75), np.full(4, 0.5), pose, INTR)
    # behind, straddling the camera plane, in view, and far outside the field of view
    assert proj.index.tolist() == [2]


def test_clip_boxes() -> None:
    boxes = np.array([[-10.0, 5.0, 30.0, 20.0], [630.0, 470.0, 20.0, 20.0]])
    np.testing.assert_allclose(clip_boxes(boxes, 640, 480), [[0, 5, 20, 20], [630, 470, 10, 10]])
