"""Synthetic views: image size, people where the pinhole model projects them, clothing."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.platform import Pose
from simnet.sensing.camera import Intrinsics, project_people

INTR = Intrinsics.from_fov(320, 240, np.radians(60.0))
POSE = Pose(0.0, 0.0, 3.0, 0.0, np.radians(-15.0), 0.0)
PLAIN = (40, 40, 40)


def _people(xy, heading, ids=None, phase=None):
    from simnet.vision.render.scene import People

    xy = np.atleast_2d(np.asarray(xy, float))
    n = len(xy)
    ids = np.arange(1, n + 1) if ids is None else np.asarray(ids)
    return People(
        ids, xy, np.asarray(heading, float).reshape(n), np.full(n, 1.75), np.full(n, 0.5), phase
    )


def _drawn_box(img: np.ndarray) -> np.ndarray:
    ys, xs = np.nonzero((img != PLAIN).any(axis=2))
    return np.array([xs.min(), ys.min(), xs.max() + 1 - xs.min(), ys.max() + 1 - ys.min()], float)


def _iou(a: np.ndarray, b: np.ndarray) -> float:
    x0, y0 = max(a[0], b[0]), max(a[1], b[1])
    x1, y1 = min(a[0] + a[2], b[0] + b[2]), min(a[1] + a[3], b[1] + b[3])
    inter = max(x1 - x0, 0) * max(y1 - y0, 0)
    return inter / (a[2] * a[3] + b[2] * b[3] - inter)


def test_frame_has_configured_size_and_background(cv2_mod) -> None:
    from simnet.vision.render.palette import Palette
    from simnet.vision.render.scene import ground_background, render_view

    img = render_view(_people([8.0, 0.0], [0.0]), POSE, INTR, Palette(1))
    assert img.shape == (240, 320, 3) and img.dtype == np.uint8
    bg = ground_background(POSE, INTR)
    assert bg.shape == img.shape
    # the horizon: sky at the top row, ground at the bottom row (camera 3 m up, pitched down)
    assert (bg[0] != bg[-1]).any()


@pytest.mark.parametrize(
    ("xy", "heading"),
    [([6.0, 0.0], 0.0), ([10.0, 2.0], np.pi / 2), ([5.0, -1.5], np.pi), ([14.0, 3.0], 2.0)],
)
def test_person_appears_where_the_camera_projects_them(xy, heading, cv2_mod) -> None:
    """The drawn figure spans its cylinder's box from head to feet, lies inside it, and
    fills most of its width when seen from the front or back (a side view is thinner)."""
    from simnet.vision.render.palette import Palette
    from simnet.vision.render.scene import render_view

    people = _people(xy, [heading])
    background = np.full((240, 320, 3), PLAIN, np.uint8)
    img = render_view(people, POSE, INTR, Palette(1), background)
    proj = project_people(people.xy, people.height, people.width, POSE, INTR)
    box = proj.boxes[0]
    drawn = _drawn_box(img)
    assert abs(drawn[1] - box[1]) <= 0.04 * box[3] + 1  # head top
    assert abs(drawn[1] + drawn[3] - box[1] - box[3]) <= 0.04 * box[3] + 1.5  # feet
    slack = 2.0 + 0.03 * box[2]  # anti-aliased line ends and rounded line widths
    assert drawn[0] >= box[0] - slack and drawn[0] + drawn[2] <= box[0] + box[2] + slack
    assert abs(drawn[0] + drawn[2] / 2 - box[0] - box[2] / 2) <= 0.1 * box[2] + 1
    bearing = np.arctan2(xy[1], xy[0])
    if abs(np.cos(heading - bearing)) > 0.9:  # front or back view
        assert _iou(drawn, box) > 0.7


def test_front_and_back_show_different_clothes(cv2_mod) -> None:
    from simnet.sensing.camera import project, to_camera
    from simnet.vision.render.figure import J, figure_joints
    from simnet.vision.render.palette import Palette
    from simnet.vision.render.scene import render_view

    palette = Palette(3)
    colors = palette.clothing(1)
    assert not np.array_equal(colors[0], colors[1])
    views = {}
    for name, heading in (("front", np.pi), ("back", 0.0)):  # facing the camera / away
        people = _people([6.0, 0.0], [heading])
        img = render_view(people, POSE, INTR, palette, np.full((240, 320, 3), PLAIN, np.uint8))
        joints = figure_joints(people.xy, people.heading, people.height, people.width)
        chest = project(
            to_camera(joints[0, [J["r_shoulder"], J["l_shoulder"], J["r_hip"], J["l_hip"]]], POSE),
            INTR,
        )
        u, v = np.rint(chest.mean(axis=0)).astype(int)
        views[name] = img[v, u]
    np.testing.assert_array_equal(views["front"], colors[0])
    np.testing.assert_array_equal(views["back"], colors[1])


def test_nearer_person_is_drawn_over_farther(cv2_mod) -> None:
    from simnet.vision.render.palette import Palette
    from simnet.vision.render.scene import render_view

    palette = Palette(2)
    people = _people([[5.0, 0.0], [9.0, 0.0]], [np.pi, np.pi], ids=[1, 2])
    img = render_view(people, POSE, INTR, palette, np.full((240, 320, 3), PLAIN, np.uint8))
    near_box = project_people(people.xy[:1], people.height[:1], people.width[:1], POSE, INTR).boxes[
        0
    ]
    u, v = int(near_box[0] + near_box[2] / 2), int(near_box[1] + 0.35 * near_box[3])
    np.testing.assert_array_equal(img[v, u], palette.clothing(1)[0])


def test_clothing_is_a_function_of_seed_and_identity() -> None:
    from simnet.vision.render.palette import person_clothing

    np.testing.assert_array_equal(person_clothing(7, 3), person_clothing(7, 3))
    assert not np.array_equal(person_clothing(7, 3), person_clothing(7, 4))
    assert not np.array_equal(person_clothing(7, 3), person_clothing(8, 3))


def test_rendered_measurement_sees_identity_and_orientation(cv2_mod) -> None:
    """color-hist features of rendered people: the same person seen from the same side at
    two places is closer than the same person's front and back (front and back tops have
    different colours), and other people are farther still."""
    from simnet.sensing.camera import project_people
    from simnet.vision.embedders.color_hist import ColorHistEmbedder
    from simnet.vision.rendered import RenderedMeasurement
    from simnet.world.base import WorldState

    meas = RenderedMeasurement(INTR, ColorHistEmbedder(), None, seed=11)

    def features(ids, xy, heading):
        n = len(ids)
        world = WorldState(
            0.0, np.asarray(ids), np.asarray(xy, float), np.zeros((n, 2)),
            np.asarray(heading, float), np.full(n, 1.75), np.full(n, 0.5),
        )  # fmt: skip
        boxes = project_people(world.xy, world.height, world.width, POSE, INTR).boxes
        return meas.measure(world, POSE, boxes).features

    ids = np.arange(1, 9)
    xy_a = np.column_stack([np.full(8, 7.0), np.linspace(-3, 3, 8)])
    xy_b = xy_a + np.array([1.5, 0.4])
    front_a = features(ids, xy_a, np.full(8, np.pi))
    front_b = features(ids, xy_b, np.full(8, np.pi))
    back_a = features(ids, xy_a, np.zeros(8))
    same_side = np.linalg.norm(front_a - front_b, axis=1)
    turned = np.linalg.norm(front_a - back_a, axis=1)
    others = np.linalg.norm(front_a[:, None] - front_b[None], axis=2)[~np.eye(8, dtype=bool)]
    # measured: same side 0.16-0.24, turned 0.59-0.73, other people median 1.0
    assert (same_side < turned).all()
    assert np.median(same_side) < np.median(turned) < np.median(others)
