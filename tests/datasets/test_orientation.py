"""Headings from motion: ground-plane (homography) and image-plane estimates."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.datasets.orientation import (
    apply_homography,
    fill_along_tracks,
    fit_homography,
    homography_jacobian,
    relative_heading,
    track_rates,
)
from simnet.datasets.tables import BoxTable
from simnet.platform import Pose
from simnet.sensing.camera import Intrinsics, project_people
from simnet.world.crowd import wrap_angle

POSE = Pose(0.0, 0.0, 5.0, 0.0, np.radians(-20), 0.0)
INTR = Intrinsics.from_fov(640, 480, np.radians(60))
FPS = 10.0


def walking_table(world: bool) -> tuple[BoxTable, np.ndarray]:
    """Eight people walking straight in eight directions, seen by POSE; true rel heading."""
    frames, ids, boxes, xy, rel = [], [], [], [], []
    for p in range(8):
        h = p * np.pi / 4
        start = np.array([14.0 + (p % 3), -3.0 + p * 0.8])
        for k in range(30):
            pos = start + 1.3 * (k / FPS) * np.array([np.cos(h), np.sin(h)])
            proj = project_people(pos[None], np.array([1.75]), np.array([0.5]), POSE, INTR)
            assert proj.index.tolist() == [0]
            frames.append(k + 1)
            ids.append(p + 1)
            boxes.append(proj.boxes[0])
            xy.append(pos)
            rel.append(h - np.arctan2(pos[1], pos[0]))
    xy_arr = np.array(xy) if world else np.full((len(xy), 2), np.nan)
    table = BoxTable.build(np.array(frames), np.array(boxes), ids=np.array(ids), xy=xy_arr)
    order = np.argsort(np.array(frames), kind="stable")
    return table, np.array(rel)[order]


def test_homography_fit_recovers_a_known_map() -> None:
    h = np.array([[0.02, 0.001, -3.0], [0.0005, -0.03, 12.0], [1e-5, 2e-4, 1.0]])
    src = np.random.default_rng(0).uniform(0, 640, (50, 2))
    dst = apply_homography(h, src)
    np.testing.assert_allclose(fit_homography(src, dst), h, rtol=1e-6, atol=1e-10)
    jac = homography_jacobian(h, src[:3])
    eps = 1e-4
    shifted = src[:3] + np.array([eps, 0.0])
    num = (apply_homography(h, shifted) - apply_homography(h, src[:3])) / eps
    np.testing.assert_allclose(jac[:, :, 0], num, rtol=1e-3)


def test_rates_and_fill_along_tracks() -> None:
    ids = np.array([1, 1, 1, 2, 2, 1])
    frame = np.array([1, 2, 3, 1, 3, 5])
    vals = np.array([0.0, 1.0, 2.0, 10.0, 14.0, 6.0])[:, None]
    r = track_rates(ids, frame, vals, half_window=1)[:, 0]
    # track 1 rows at frames 1,2,3,5 -> (1-0)/1, (2-0)/2, (6-1)/3, (6-2)/2; track 2: 4/2
    np.testing.assert_allclose(r, [1.0, 1.0, 5 / 3, 2.0, 2.0, 2.0])
    v = np.array([np.nan, 3.0, np.nan, np.nan, np.nan, np.nan])
    np.testing.assert_array_equal(
        fill_along_tracks(ids, frame, v), [3.0, 3.0, 3.0, np.nan, np.nan, 3.0]
    )


@pytest.mark.parametrize(("world", "tol_deg"), [(True, 1.0), (False, 5.0)])
def test_relative_heading_matches_the_truth(world: bool, tol_deg: float) -> None:
    table, rel_true = walking_table(world)
    rel, heading, vel = relative_heading(table, INTR.focal, FPS, half_window=3)
    err = np.degrees(np.abs(wrap_angle(rel - rel_true)))
    assert np.median(err) < tol_deg
    assert err.max() < 2 * tol_deg
    if world:
        np.testing.assert_allclose(np.hypot(*vel.T), 1.3, rtol=1e-6)
        order = np.argsort(np.tile(np.arange(30), 8), kind="stable")  # table is frame-sorted
        true_h = np.repeat(np.arange(8) * np.pi / 4, 30)[order]
        assert np.abs(wrap_angle(heading - true_h)).max() < 1e-6
    else:
        assert np.isnan(heading).all()


def test_people_standing_still_have_unknown_heading() -> None:
    table = BoxTable.build(np.arange(1, 6), np.tile([100.0, 100, 40, 100], (5, 1)), ids=np.ones(5))
    rel, _, _ = relative_heading(table, 500.0, 10.0)
    assert np.isnan(rel).all()
