"""Walkway maps: Poisson arrivals, corridor paths, departures, camera-to-camera sequencing."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from simnet.errors import InputError
from simnet.world.config import WalkwayWorldConfig
from simnet.world.walkway import WalkwayWorld, lane_waypoints


def segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    u = np.clip(((p - a) @ ab) / (ab @ ab), 0.0, 1.0)
    return np.hypot(*(p - (a + u[:, None] * ab)).T)


def test_lane_offsets() -> None:
    pts = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    out = lane_waypoints(pts, np.array([4.0, 4.0]), 0.25)
    # right of travel along +x is -y; the corner moves along the mean normal
    np.testing.assert_allclose(out[0], [0.0, -1.0])
    np.testing.assert_allclose(out[2], [11.0, 10.0])
    np.testing.assert_allclose(out[1], [10.0 + 1 / np.sqrt(2), -1 / np.sqrt(2)])


def test_arrivals_are_poisson_and_people_stay_in_corridors() -> None:
    cfg = WalkwayWorldConfig(warm_up=0.0)
    w = WalkwayWorld(cfg, np.random.default_rng(0))
    corr = [(np.array(cfg.points[c.a]), np.array(cfg.points[c.b]), c.width) for c in cfg.corridors]
    duration = 600.0
    for t in np.arange(0.0, duration, 1.0):
        s = w.state(float(t))
        if len(s):
            d = np.min([segment_distance(s.xy, a, b) - wd / 2 for a, b, wd in corr], axis=0)
            assert d.max() < 0.5  # within the corridor width (small corner cut)
    arrivals = w._next_id - 1
    rate = sum(e.rate for e in cfg.entries) * duration  # 0.3 /s * 600 s = 180
    assert abs(arrivals - rate) < 4 * np.sqrt(rate)


def test_people_leave_and_are_seen_in_one_corridor_then_another() -> None:
    cfg = WalkwayWorldConfig(warm_up=0.0)
    w = WalkwayWorld(cfg, np.random.default_rng(1))
    first_seen: dict[str, dict[int, float]] = {"west": {}, "east": {}}
    for t in np.arange(0.0, 400.0, 0.5):
        s = w.state(float(t))
        for name, x0, x1 in (("west", 2.0, 20.0), ("east", 65.0, 88.0)):
            zone = (s.xy[:, 0] > x0) & (s.xy[:, 0] < x1) & (np.abs(s.xy[:, 1] - 20) < 2.5)
            for pid in s.ids[zone]:
                first_seen[name].setdefault(int(pid), float(t))
    both = set(first_seen["west"]) & set(first_seen["east"])
    assert len(both) >= 5  # people cross the map: seen by a west camera, later by an east one
    gaps = [abs(first_seen["east"][p] - first_seen["west"][p]) for p in both]
    assert min(gaps) > 25.0  # 45 m apart at <= 2.5 m/s
    final = w.state(400.0)
    assert len(final) < w._next_id - 1  # many have left
    assert not (set(first_seen["west"]) - set(range(1, w._next_id)))


def test_warm_up_fills_the_map() -> None:
    w = WalkwayWorld(WalkwayWorldConfig(warm_up=120.0), np.random.default_rng(2))
    assert len(w.state(0.0)) > 5


def test_map_errors() -> None:
    with pytest.raises(ValidationError, match="unknown map point"):
        WalkwayWorldConfig(entries=[{"point": "nowhere", "rate": 0.1}])
    cfg = WalkwayWorldConfig(
        points={"a": (0.0, 0.0), "b": (10.0, 0.0), "c": (50.0, 0.0)},
        corridors=[{"a": "a", "b": "b"}],
        entries=[{"point": "a", "rate": 0.1}, {"point": "c", "rate": 0.1}],
    )
    with pytest.raises(InputError, match="no exit reachable from entry 'a'"):
        WalkwayWorld(cfg, np.random.default_rng(0))
