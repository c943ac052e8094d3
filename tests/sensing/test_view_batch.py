"""Views of several cameras computed in one batch equal the per-camera views bit for bit.

The run outputs depend on every bit of a view (detector draws are compared with visibilities,
boxes are logged), so the batched geometry of :mod:`simnet.sensing.batch` is checked against
:func:`simnet.sensing.synthetic.people_in_view` on crowded random scenes: masts at several
heights and pitches, cameras inside the crowd (people behind and beside the camera), rolls,
different image sizes, minimum heights and visibilities.
"""

from __future__ import annotations

import numpy as np
import pytest

from simnet.platform import Pose
from simnet.sensing.batch import ViewBatch, ViewRequest, views_at
from simnet.sensing.camera import Intrinsics
from simnet.sensing.synthetic import InView, people_in_view
from simnet.world.base import WorldState


def _world(rng: np.random.Generator, n: int) -> WorldState:
    return WorldState(
        t=0.0,
        ids=np.arange(1, n + 1, dtype=np.int64),
        xy=rng.uniform(0.0, 40.0, (n, 2)),
        velocity=np.zeros((n, 2)),
        heading=rng.uniform(-np.pi, np.pi, n),
        height=rng.uniform(1.5, 1.95, n),
        width=rng.uniform(0.35, 0.55, n),
    )


def _request(rng: np.random.Generator) -> ViewRequest:
    inside = rng.random() < 0.3  # some cameras stand in the crowd
    lo, hi = (5.0, 35.0) if inside else (-15.0, 55.0)
    pose = Pose(
        float(rng.uniform(lo, hi)),
        float(rng.uniform(lo, hi)),
        float(rng.uniform(1.5, 30.0)),
        float(rng.uniform(-np.pi, np.pi)),
        float(rng.uniform(-1.2, 0.05)),
        float(rng.uniform(-0.2, 0.2)) if rng.random() < 0.3 else 0.0,
    )
    w, h = [(1280, 720), (960, 540), (640, 480)][int(rng.integers(3))]
    intr = Intrinsics.from_fov(w, h, float(np.radians(rng.uniform(50.0, 100.0))))
    return ViewRequest(
        pose,
        intr,
        float(rng.choice([0.0, 10.0, 25.0])),
        int(rng.choice([10, 10, 6])),
        float(rng.choice([0.0, 0.0, 0.3])),
    )


def _same(a: InView, b: InView) -> None:
    for name in ("rows", "boxes", "visibility", "depth", "rel_heading"):
        x, y = getattr(a, name), getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, name
        assert x.tobytes() == y.tobytes(), name


@pytest.mark.parametrize("n_people", [0, 1, 7, 60])
def test_batched_views_equal_single_views(n_people: int) -> None:
    rng = np.random.default_rng(n_people)
    for _ in range(12):
        world = _world(rng, n_people)
        reqs = [_request(rng) for _ in range(int(rng.integers(1, 9)))]
        got = views_at(world, reqs)
        assert len(got) == len(reqs)
        for view, r in zip(got, reqs, strict=True):
            ref = people_in_view(
                world, r.pose, r.intr, r.min_height, r.grid, None, r.min_visibility
            )
            _same(view, ref)


def test_batch_sees_people_and_occlusion() -> None:
    # two people in front of one camera, the farther one 0.4 m aside: partly hidden
    world = WorldState(
        t=0.0,
        ids=np.array([1, 2], np.int64),
        xy=np.array([[10.0, 0.0], [20.0, 0.4]]),
        velocity=np.zeros((2, 2)),
        heading=np.zeros(2),
        height=np.full(2, 1.8),
        width=np.full(2, 0.5),
    )
    intr = Intrinsics.from_fov(960, 540, np.radians(60.0))
    req = ViewRequest(Pose(0.0, 0.0, 1.7, 0.0, 0.0, 0.0), intr, 0.0, 10, 0.0)
    behind = ViewRequest(Pose(30.0, 0.0, 1.7, 0.0, 0.0, 0.0), intr, 0.0, 10, 0.0)
    front, back = views_at(world, [req, behind])
    assert front.rows.tolist() == [0, 1]
    assert front.visibility[0] == 1.0 and 0.0 < front.visibility[1] < 1.0
    assert len(back.rows) == 0  # everyone behind the second camera


class _Cam:
    """The attributes of a synthetic camera that :class:`ViewBatch` reads."""

    def __init__(self, r: ViewRequest) -> None:
        self.intr, self.min_height = r.intr, r.min_height
        self.grid, self.min_visibility = r.grid, r.min_visibility


def test_view_batch_computes_each_time_once_for_the_cameras_due() -> None:
    rng = np.random.default_rng(3)
    world = _world(rng, 30)
    reqs = [_request(rng) for _ in range(4)]
    calls: list[tuple[int, float]] = []

    def pose(j: int, t: float) -> Pose:
        calls.append((j, t))
        return reqs[j].pose

    batch = ViewBatch([_Cam(r) for r in reqs], pose, lambda t: world)  # type: ignore[misc]
    for j, t in enumerate([0.5, 0.5, 0.7, 0.5]):
        batch.set_due(j, t)
    for j in (3, 0, 1):
        r = reqs[j]
        ref = people_in_view(world, r.pose, r.intr, r.min_height, r.grid, None, r.min_visibility)
        _same(batch.view(j, 0.5), ref)
    assert sorted(calls) == [(0, 0.5), (1, 0.5), (3, 0.5)]  # one pass for the three due
    empty = ViewBatch(
        [_Cam(r) for r in reqs],
        pose,
        lambda t: _world(rng, 0),  # type: ignore[misc]
    )
    calls.clear()
    assert len(empty.view(2, 1.0).rows) == 0 and calls == []  # no pose for an empty world
