"""Visible fraction from depth-ordered overlap; occluded people are not detected."""

from __future__ import annotations

import numpy as np

from simnet.platform import Pose
from simnet.sensing.camera import Intrinsics
from simnet.sensing.detector import DetectorParams
from simnet.sensing.keypoints import KeypointParams
from simnet.sensing.occlusion import visible_fraction
from simnet.sensing.synthetic import SyntheticSensor
from simnet.world.base import WorldState


def test_hand_built_cases() -> None:
    boxes = np.array(
        [
            [100.0, 100.0, 40.0, 100.0],  # nearest
            [100.0, 100.0, 40.0, 100.0],  # exactly behind it
            [120.0, 100.0, 40.0, 100.0],  # right half uncovered
            [300.0, 100.0, 40.0, 100.0],  # alone
            [-20.0, 100.0, 40.0, 100.0],  # half outside the image
        ]
    )
    depth = np.array([1.0, 2.0, 3.0, 1.0, 1.0])
    vis = visible_fraction(boxes, depth, (640, 480))
    np.testing.assert_allclose(vis, [1.0, 0.0, 0.5, 1.0, 0.5])


def test_no_image_no_truncation_and_equal_depths_do_not_occlude() -> None:
    boxes = np.array([[-20.0, 0.0, 40.0, 10.0], [-20.0, 0.0, 40.0, 10.0]])
    np.testing.assert_allclose(visible_fraction(boxes, np.array([1.0, 1.0])), [1.0, 1.0])


def test_resolution_is_one_grid_cell() -> None:
    rng = np.random.default_rng(3)
    a = np.array([[0.0, 0.0, 100.0, 100.0]])
    for _ in range(50):
        cut = rng.uniform(0, 100)
        b = np.array([[0.0, 0.0, cut, 100.0]])
        vis = visible_fraction(np.vstack([b, a]), np.array([1.0, 2.0]), grid=20)[1]
        assert abs(vis - (1 - cut / 100)) <= 1 / 20 + 1e-12


def _sensor(rng: np.random.Generator) -> SyntheticSensor:
    return SyntheticSensor(
        "cam",
        Intrinsics.from_fov(640, 480, np.radians(60)),
        10.0,
        0.0,
        5.0,
        DetectorParams(p_detect=1.0, min_visibility=0.1, clutter_rate=0.0),
        KeypointParams(),
        None,
        0,
        rng,
        np.random.default_rng(1),
    )


def test_person_fully_behind_another_is_never_detected() -> None:
    pose = Pose(0, 0, 1.6, 0.0, 0.0, 0.0)  # level camera: a smaller person right behind
    world = WorldState(
        0.0,
        np.array([1, 2]),
        np.array([[6.0, 0.0], [9.0, 0.0]]),
        np.zeros((2, 2)),
        np.zeros(2),
        np.array([1.9, 1.6]),
        np.array([0.6, 0.4]),
    )
    sensor = _sensor(np.random.default_rng(0))
    seen = []
    for k in range(200):
        obs = sensor.observe(k + 1, k / 10, pose, world)
        assert obs.truth_ids.tolist() == [1, 2]
        assert obs.truth_visibility[1] == 0.0
        seen.extend(obs.det_person.tolist())
    assert seen.count(2) == 0
    assert seen.count(1) == 200


def test_truth_can_leave_out_hidden_people() -> None:
    pose = Pose(0, 0, 1.6, 0.0, 0.0, 0.0)
    world = WorldState(
        0.0,
        np.array([1, 2]),
        np.array([[6.0, 0.0], [9.0, 0.0]]),
        np.zeros((2, 2)),
        np.zeros(2),
        np.array([1.9, 1.6]),
        np.array([0.6, 0.4]),
    )
    sensor = _sensor(np.random.default_rng(0))
    sensor.min_visibility = 0.3
    assert sensor.observe(1, 0.0, pose, world).truth_ids.tolist() == [1]
