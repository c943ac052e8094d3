"""Random-waypoint walkers: region, speeds, smooth heading, time-grid determinism."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import TypeAdapter, ValidationError

from simnet.world.config import WalkersWorldConfig, WorldConfig
from simnet.world.crowd import Crowd, step_crowd, wrap_angle
from simnet.world.walkers import RandomWaypointWorld


def world(seed: int = 0, **kw: object) -> RandomWaypointWorld:
    cfg = WalkersWorldConfig(n_walkers=25, region=(0.0, 0.0, 30.0, 20.0), **kw)
    return RandomWaypointWorld(cfg, np.random.default_rng(seed))


def test_people_stay_in_the_region_at_plausible_speeds() -> None:
    w = world()
    xs, speeds = [], []
    for t in np.arange(0.0, 120.0, 0.5):
        s = w.state(float(t))
        assert len(s) == 25 and s.ids.tolist() == list(range(1, 26))
        xs.append(s.xy)
        speeds.append(np.hypot(*s.velocity.T))
    xy, v = np.concatenate(xs), np.concatenate(speeds)
    assert (xy[:, 0] > -0.5).all() and (xy[:, 0] < 30.5).all()
    assert (xy[:, 1] > -0.5).all() and (xy[:, 1] < 20.5).all()
    assert v.max() <= 1.2 * 2.5 + 1e-9
    moving = v[v > 0.2]
    assert 1.0 < np.median(moving) < 1.6  # speed distribution mean 1.3 m/s


def test_heading_follows_direction_of_travel() -> None:
    w = world(1)
    err = []
    for t in np.arange(5.0, 60.0, 0.5):
        s = w.state(float(t))
        fast = np.hypot(*s.velocity.T) > 0.8
        travel = np.arctan2(s.velocity[fast, 1], s.velocity[fast, 0])
        err.append(np.abs(wrap_angle(s.heading[fast] - travel)))
    e = np.concatenate(err)
    assert np.median(e) < np.radians(5)
    assert np.percentile(e, 99) < np.radians(90)


def test_heading_turns_at_bounded_rate() -> None:
    w = world(2)
    prev = w.state(0.0).heading
    for t in np.arange(0.04, 20.0, 0.04):
        cur = w.state(float(t)).heading
        assert np.abs(wrap_angle(cur - prev)).max() <= np.radians(180) * 0.04 + 1e-9
        prev = cur


def test_answer_does_not_depend_on_query_pattern() -> None:
    a, b = world(7), world(7)
    for t in np.arange(0.0, 30.0, 0.1):
        a.state(float(t))
    sa, sb = a.state(30.0), b.state(30.0)
    np.testing.assert_array_equal(sa.xy, sb.xy)
    np.testing.assert_array_equal(sa.heading, sb.heading)
    with pytest.raises(ValueError, match="after it reached"):
        a.state(10.0)


def test_state_between_grid_points_extrapolates_with_velocity() -> None:
    w = world(3)
    s0 = w.state(4.0)
    s1 = w.state(4.02)  # half a grid step later
    np.testing.assert_allclose(s1.xy, s0.xy + 0.02 * s0.velocity, atol=1e-12)


def test_avoidance_keeps_walkers_apart() -> None:
    def closest(avoid: bool) -> float:
        from simnet.world.config import SteeringConfig

        crowd = Crowd()
        n = 2
        crowd.add(
            ids=np.arange(1, n + 1),
            pos=np.array([[0.0, 0.0], [10.0, 0.05]]),
            vel=np.array([[1.3, 0.0], [-1.3, 0.0]]),
            target=np.array([[10.0, 0.0], [0.0, 0.0]]),
            heading=np.array([0.0, np.pi]),
            speed=np.full(n, 1.3),
            height=np.full(n, 1.7),
            width=np.full(n, 0.5),
            wait=np.zeros(n),
        )
        cfg = SteeringConfig(avoidance=avoid)
        best = np.inf
        for _ in range(300):
            step_crowd(crowd, 0.04, cfg, 2.5)
            best = min(best, float(np.hypot(*(crowd.pos[0] - crowd.pos[1]))))
        return best

    assert closest(False) < 0.2
    assert closest(True) > 0.5


def test_world_config_union_and_errors() -> None:
    adapter = TypeAdapter(WorldConfig)
    assert isinstance(adapter.validate_python({"kind": "walkers"}), WalkersWorldConfig)
    with pytest.raises(ValidationError, match="region"):
        adapter.validate_python({"kind": "walkers", "region": [0, 0, -1, 5]})
    with pytest.raises(ValidationError, match="min <= mean <= max"):
        adapter.validate_python({"kind": "walkers", "speed": {"mean": 3.0, "max": 2.0}})
    with pytest.raises(ValidationError):
        adapter.validate_python({"kind": "teleport"})
