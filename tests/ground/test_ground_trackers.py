"""Ground-plane trackers and camera-motion compensation on hand-built scenes."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.platform import Pose
from tests.ground.scene import detections_of, view_of
from trackers import make_tracker
from trackers.ground_appearance import GroundAppearanceTracker
from trackers.ground_sort import GroundSortTracker, gated_assignment
from trackers.registry import ground_trackers, tracker_parameters

DT = 0.2


def _drone(k: int) -> Pose:
    """A drone flying along +x at 1 m/s, 18 m high, looking down 55 degrees ahead."""
    return Pose(1.0 * DT * k, 0.0, 18.0, 0.0, np.radians(-55), 0.0)


def _walkers(k: int) -> np.ndarray:
    """Three people: two walking towards each other along y (crossing at x=14), one standing."""
    t = DT * k
    return np.array(
        [[14.0 + 0.8 * t, -5.0 + 1.2 * t], [14.0 + 0.8 * t, 5.0 - 1.2 * t], [18.0, 2.0]]
    )


def test_gated_assignment_is_one_to_one_and_respects_the_gate() -> None:
    cost = np.array([[1.0, 0.5, 9.0], [0.2, 3.0, 9.0]])
    gated = np.array([[True, True, False], [True, False, False]])
    pairs, ud, ut = gated_assignment(cost, gated)
    assert pairs.tolist() == [[0, 1], [1, 0]]
    assert ud.tolist() == [] and ut.tolist() == [2]
    pairs, ud, ut = gated_assignment(cost, np.zeros_like(gated))
    assert len(pairs) == 0 and ud.tolist() == [0, 1]


def test_ground_sort_keeps_exact_ids_through_a_crossing_and_a_gap() -> None:
    """People cross each other (0.1 m apart at closest), one is missed for 3 frames, the camera
    flies on: ids 1, 2, 3 are kept from start to end, each for its person."""
    trk = GroundSortTracker(max_age=5, min_hits=2, accel=0.5, meas_floor=0.1)
    ids_of_person: dict[int, set[int]] = {0: set(), 1: set(), 2: set()}
    for k in range(40):
        pose = _drone(k)
        xy = _walkers(k)
        if 10 <= k < 13:
            xy = xy[[0, 2]]
            people = np.array([0, 2])
        else:
            people = np.arange(3)
        dets, idx = detections_of(xy, pose)
        trk.set_view(view_of(pose, DT * k))
        out = trk.step(dets, DT)
        for tid, di in zip(out.track_ids.tolist(), out.det_index.tolist(), strict=True):
            ids_of_person[int(people[idx[di]])].add(tid)
    assert ids_of_person == {0: {1}, 1: {2}, 2: {3}}
    assert trk.dropped == {"no_ground": 0, "beyond_range": 0, "truncated": 0}


def test_ground_positions_are_reported_for_the_reported_tracks() -> None:
    trk = GroundSortTracker(min_hits=1)
    for k in range(3):
        dets, idx = detections_of(_walkers(k), _drone(k))
        trk.set_view(view_of(_drone(k)))
        out = trk.step(dets, DT)
    assert len(out) == 3
    np.testing.assert_allclose(trk.reported_ground, _walkers(2)[idx[out.det_index]], atol=0.1)
    ids, x, P = trk.ground_states()
    assert x.shape == (3, 4) and P.shape == (3, 4, 4) and ids.tolist() == [1, 2, 3]


def test_a_ground_tracker_needs_a_view() -> None:
    dets, _ = detections_of(_walkers(0), _drone(0))
    with pytest.raises(ValueError, match="set_view"):
        GroundSortTracker().step(dets, DT)


def test_appearance_variant_reidentifies_after_the_camera_looked_away() -> None:
    """The camera turns away for 6 s and back; the standing person and a walker keep ids,
    a look-alike-free newcomer gets a new id."""
    rng = np.random.default_rng(0)
    feats = rng.normal(size=(4, 32))
    feats /= np.linalg.norm(feats, axis=1, keepdims=True)
    trk = GroundAppearanceTracker(min_hits=2)
    seen: dict[int, set[int]] = {}
    for k in range(80):
        away = 20 <= k < 50
        pose = Pose(0.0, 0.0, 18.0, np.pi if away else 0.0, np.radians(-55), 0.0)
        t = DT * k
        xy = np.array(
            [[14.0, 0.0], [12.0 + 0.5 * t, -4.0], [16.0, 4.0 if k >= 50 else 40.0], [60, 0]]
        )
        dets, idx = detections_of(xy, pose, feats.astype(np.float32))
        trk.set_view(view_of(pose, t))
        out = trk.step(dets, DT)
        for tid, di in zip(out.track_ids.tolist(), out.det_index.tolist(), strict=True):
            seen.setdefault(int(idx[di]), set()).add(tid)
    assert seen == {0: {1}, 1: {2}, 2: {3}}


def test_registry_builds_ground_variants() -> None:
    assert {"sort", "appearance", "rbpf", "pos-ori", "reid-mean"} <= set(ground_trackers())
    assert "n_particles" in tracker_parameters("pos-ori", frame="ground")
    assert "meas_pos" not in tracker_parameters("rbpf", frame="ground")
    assert isinstance(make_tracker("sort", {"max_age": 3}, frame="ground"), GroundSortTracker)
    assert isinstance(make_tracker("appearance", frame="ground"), GroundAppearanceTracker)
    with pytest.raises(KeyError):
        make_tracker("none", frame="ground")
    with pytest.raises(TypeError):
        make_tracker("sort", {"iou_threshold": 0.3}, frame="ground")


@pytest.mark.parametrize("name", ["sort", "appearance", "rbpf", "pos-ori"])
def test_ground_trackers_conform(name: str) -> None:
    """Unique ids, det_index in range, reset restarts ids (the conformance rules)."""
    rng = np.random.default_rng(3)
    feats = rng.normal(size=(20, 16)).astype(np.float32)
    trk = make_tracker(name, {"min_hits": 1}, frame="ground")
    for _ in range(2):
        first = None
        for k in range(15):
            xy = np.column_stack([rng.uniform(8, 30, 20), rng.uniform(-10, 10, 20)])
            dets, _ = detections_of(xy, _drone(k), feats)
            trk.set_view(view_of(_drone(k)))
            out = trk.step(dets, DT)
            assert len(np.unique(out.track_ids)) == len(out)
            assert ((out.det_index >= 0) & (out.det_index < len(dets))).all()
            assert np.isfinite(out.boxes).all()
            first = out.track_ids.min() if first is None and len(out) else first
        assert first == 1
        trk.reset()


def _static_crowd_ids(compensate: bool) -> dict[int, set[int]]:
    gx, gy = np.meshgrid(np.arange(14.0, 30.0, 3.2), np.arange(-6.0, 6.1, 3.0))
    crowd = np.column_stack([gx.ravel(), gy.ravel()])[:15]
    trk = make_tracker("sort", {"max_age": 2, "min_hits": 1, "motion_compensation": compensate})
    ids: dict[int, set[int]] = {}
    for k in range(25):
        pose = Pose(0.6 * k, 0.3 * k, 18.0, np.radians(2.0 * k), np.radians(-55), 0.0)
        dets, idx = detections_of(crowd, pose)
        trk.set_view(view_of(pose, DT * k))
        out = trk.step(dets, DT)
        for tid, di in zip(out.track_ids.tolist(), out.det_index.tolist(), strict=True):
            ids.setdefault(int(idx[di]), set()).add(tid)
    return ids


def test_motion_compensation_keeps_the_ids_of_a_static_crowd() -> None:
    """A drone flies 3 m/s sideways-forward and turns 10 degrees/s over 15 standing people:
    with compensation every person keeps one id; without, SORT loses most of them."""
    with_mc = _static_crowd_ids(True)
    assert len(with_mc) >= 12
    assert all(len(v) == 1 for v in with_mc.values())
    assert len(set().union(*with_mc.values())) == len(with_mc)
    without = _static_crowd_ids(False)
    assert sum(len(v) for v in without.values()) > 2 * len(without)


def test_closed_form_ground_update_equals_the_generic_kalman_update() -> None:
    from trackers.kalman import GROUND_H, ground_update, kf_update

    rng = np.random.default_rng(2)
    A = rng.normal(size=(5, 4, 4))
    P = A @ np.swapaxes(A, 1, 2) + np.eye(4)
    B = rng.normal(size=(5, 2, 2))
    R = B @ np.swapaxes(B, 1, 2) + 0.1 * np.eye(2)
    x, z = rng.normal(size=(5, 4)), rng.normal(size=(5, 2))
    xa, Pa = ground_update(x, P, z, R)
    xb, Pb = kf_update(x, P, z, GROUND_H, R)
    np.testing.assert_allclose(xa, xb, atol=1e-10)
    np.testing.assert_allclose(Pa, Pb, atol=1e-10)


def test_ground_rbpf_tracks_the_crossing_scene() -> None:
    """The paper's pos-ori preset on the ground: the three people of the crossing scene keep
    one id each (the filter is random: its own seeded stream)."""
    trk = make_tracker(
        "pos-ori", {"min_hits": 2, "n_particles": 10}, rng=np.random.default_rng(0), frame="ground"
    )
    rng = np.random.default_rng(4)
    feats = rng.normal(size=(3, 16)).astype(np.float32)
    feats /= np.linalg.norm(feats, axis=1, keepdims=True)
    ids: dict[int, set[int]] = {}
    for k in range(40):
        dets, idx = detections_of(_walkers(k), _drone(k), feats)
        trk.set_view(view_of(_drone(k), DT * k))  # type: ignore[attr-defined]
        out = trk.step(dets, DT)
        for tid, di in zip(out.track_ids.tolist(), out.det_index.tolist(), strict=True):
            if di >= 0:
                ids.setdefault(int(idx[di]), set()).add(tid)
    assert sorted(len(v) for v in ids.values()) == [1, 1, 1]
    assert len(set().union(*ids.values())) == 3


# --- regression tests of the drone_swarm diagnosis (docs/ground.md, "What was wrong") -----


def test_assignment_with_a_new_track_option_takes_no_pair_costlier_than_a_birth() -> None:
    """The largest assignment matched detection 0 to a far track (cost 20) so that detection 1
    could take track 0; with a birth cost of 10 the cheaper solution is 0 -> 0, 1 new."""
    cost = np.array([[1.0, 20.0], [3.0, np.inf]])
    gated = np.array([[True, True], [True, False]])
    pairs, _, _ = gated_assignment(cost, gated)
    assert pairs.tolist() == [[0, 1], [1, 0]]
    pairs, ud, ut = gated_assignment(cost, gated, unmatched_cost=10.0)
    assert pairs.tolist() == [[0, 0]] and ud.tolist() == [1] and ut.tolist() == [1]
    pairs, _, _ = gated_assignment(cost, gated, unmatched_cost=np.array([0.5, 10.0]))
    assert pairs.tolist() == [[1, 0]]


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _with_distance(f: np.ndarray, other: np.ndarray, d: float) -> np.ndarray:
    """A unit vector at cosine distance ``d`` from ``f`` in the plane of ``f`` and ``other``."""
    o = _unit(other - (other @ f) * f)
    return ((1.0 - d) * f + np.sqrt(1.0 - (1.0 - d) ** 2) * o).astype(np.float32)


def test_a_newcomer_unlike_the_lost_person_does_not_take_its_track() -> None:
    """Person 0 is seen for 4 s, then the camera looks away for 6 s while person 0 leaves;
    back, a newcomer (cosine distance 0.5 to person 0, within max_cosine 0.6 but above
    app_new 0.4) stands 12 m from person 0's last position, reachable in the gap. It gets
    a new id (the largest assignment gave it person 0's); the same newcomer at distance
    0.3 is taken as person 0."""
    rng = np.random.default_rng(1)
    f0 = _unit(rng.normal(size=32))
    for d, expect_same in ((0.5, False), (0.3, True)):
        fn = _with_distance(f0, rng.normal(size=32), d)
        trk = GroundAppearanceTracker(min_hits=2, max_cosine=0.6, app_new=0.4)
        seen: dict[str, set[int]] = {"p0": set(), "new": set()}
        for k in range(70):
            away = 20 <= k < 50
            pose = Pose(0.0, 0.0, 18.0, np.pi if away else 0.0, np.radians(-55), 0.0)
            t = DT * k
            if k < 50:
                xy, feats, who = np.array([[12.0, -2.0 + 0.5 * t]]), f0[None], "p0"
            else:
                xy, feats, who = np.array([[12.0, -12.0]]), fn[None], "new"
            dets, _ = detections_of(xy, pose, feats.astype(np.float32))
            trk.set_view(view_of(pose, t))
            out = trk.step(dets, DT)
            seen[who] |= set(out.track_ids.tolist())
        assert seen["p0"] == {1}
        assert seen["new"] == ({1} if expect_same else {2})


def test_a_followed_person_keeps_its_track_through_one_poor_feature() -> None:
    """A walker followed frame by frame has three frames whose feature is at cosine distance
    0.8 from its mean (calibrated features reach that); the position test keeps the match
    (with the appearance gate on every pair, those frames started a second track)."""
    rng = np.random.default_rng(2)
    f0 = _unit(rng.normal(size=32))
    bad = _with_distance(f0, rng.normal(size=32), 0.8)
    trk = GroundAppearanceTracker(min_hits=2)
    ids: set[int] = set()
    for k in range(20):
        pose = _drone(k)
        xy = np.array([[14.0 + 0.3 * DT * k, 1.0]])
        feats = (bad if 10 <= k < 13 else f0)[None].astype(np.float32)
        dets, _ = detections_of(xy, pose, feats)
        trk.set_view(view_of(pose, DT * k))
        ids |= set(trk.step(dets, DT).track_ids.tolist())
    assert ids == {1}


def test_projection_jacobian_matches_finite_differences() -> None:
    from trackers.ground_camera import project_ground_jacobian

    view = view_of(_drone(3))
    xy = np.array([[14.0, 2.0], [25.0, -6.0]])
    uv, J = project_ground_jacobian(view, xy)
    np.testing.assert_allclose(uv, view.project_ground(xy))
    h = 1e-5
    for k in range(2):
        e = np.zeros(2)
        e[k] = h
        num = (view.project_ground(xy + e) - view.project_ground(xy - e)) / (2 * h)
        np.testing.assert_allclose(J[:, :, k], num, rtol=1e-6, atol=1e-6)


def test_a_miss_counts_only_where_the_track_is_surely_in_view() -> None:
    """A track at the image centre with a small covariance is in view; the same track with
    a 10 m std, or one 0.3 m inside the left image edge with a 1 m std, is not (a person
    perhaps just outside the image is not a missed detection)."""
    pose = _drone(0)
    view = view_of(pose)
    trk = GroundSortTracker(view_sigma=2.0)
    trk.set_view(view)
    centre = np.array([18.0 / np.tan(np.radians(55)), 0.0])
    # a ground point 0.3 m inside the left edge, at the centre row's depth
    u = np.linspace(0.0, 60.0, 601)
    from trackers.ground_projection import ray_ground

    _, g = ray_ground(np.column_stack([u, np.full_like(u, view.cy)]), view)
    step = np.hypot(*(g[1] - g[0]))
    edge = g[round(0.3 / step)]
    trk._x = np.array([[*centre, 0, 0], [*centre, 0, 0], [*edge, 0, 0], [*edge, 0, 0]], float)
    P = np.zeros((4, 4, 4))
    for i, s in enumerate([0.2, 10.0, 1.0, 0.01]):
        P[i, :2, :2] = s**2 * np.eye(2)
    trk._P = P
    assert trk._in_view().tolist() == [1, 0, 0, 1]


def test_assignment_with_births_is_optimal_on_random_gates() -> None:
    """The direct pairing of uncontested detections plus the Hungarian algorithm on the rest
    reaches the optimum of the full augmented matrix (500 random sparse gates)."""
    from scipy.optimize import linear_sum_assignment

    rng = np.random.default_rng(3)
    for _ in range(500):
        n, k = rng.integers(1, 9, 2)
        cost = rng.uniform(0.0, 10.0, (n, k))
        u = rng.uniform(2.0, 10.0, n)
        gated = (rng.random((n, k)) < 0.3) & (cost < u[:, None])
        pairs, ud, _ = gated_assignment(cost, gated, u)
        assert len(set(pairs[:, 0])) == len(pairs) and len(set(pairs[:, 1])) == len(pairs)
        assert gated[pairs[:, 0], pairs[:, 1]].all()
        got = cost[pairs[:, 0], pairs[:, 1]].sum() + u[ud].sum()
        aug = np.full((n, k + n), 1e9)
        aug[:, :k] = np.where(gated, cost, 1e9)
        aug[np.arange(n), k + np.arange(n)] = u
        r, c = linear_sum_assignment(aug)
        assert got == pytest.approx(aug[r, c].sum(), abs=1e-9)
