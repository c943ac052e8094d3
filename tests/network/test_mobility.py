"""Mobility models: exact positions of the deterministic ones, bounds of the random one."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from simnet.errors import InputError
from simnet.mobility import MobilityConfig, build_mobility
from simnet.platform import Platform, PlatformConfig


def _mob(cfg: dict, origin=(0.0, 0.0, 10.0), base: Path | None = None, seed: int = 0):  # type: ignore[no-untyped-def]
    m = MobilityConfig.model_validate(cfg)
    return build_mobility(m, np.array(origin), np.random.default_rng(seed), base)


def test_default_is_fixed_and_platform_uses_it() -> None:
    p = Platform(PlatformConfig(), np.random.default_rng(0))
    assert p.mobility.position(123.0).tolist() == [0.0, 0.0, 5.0]
    assert p.mobility.heading(1.0) is None


def test_waypoints_once_and_loop_with_altitude() -> None:
    cfg = {"kind": "waypoints", "waypoints": [[30, 0], [30, 40, 50]], "speed": 5.0}
    once = _mob({**cfg, "mode": "once"})
    assert once.position(3.0).tolist() == pytest.approx([15, 0, 10])
    # second leg: (30,0,10) -> (30,40,50): length sqrt(40^2+40^2) = 56.57 m
    leg2 = math.hypot(40, 40) / 5.0
    assert once.position(6.0 + leg2 / 2).tolist() == pytest.approx([30, 20, 30])
    assert once.position(1000.0).tolist() == pytest.approx([30, 40, 50])
    assert once.heading(3.0) == pytest.approx(0.0)
    assert once.heading(7.0) == pytest.approx(math.pi / 2)
    assert once.heading(1000.0) is None
    loop = _mob({**cfg, "mode": "loop"})
    period = 6.0 + leg2 + math.dist((30, 40, 50), (0, 0, 10)) / 5.0
    for t in (1.0, 7.5, 20.0):
        assert loop.position(t + 3 * period).tolist() == pytest.approx(loop.position(t).tolist())


def test_waypoint_pause() -> None:
    m = _mob(
        {"kind": "waypoints", "waypoints": [[10, 0]], "speed": 1.0, "pause": 5.0, "mode": "once"}
    )
    assert m.position(12.0).tolist() == pytest.approx([10, 0, 10])
    assert m.position(15.0).tolist() == pytest.approx([10, 0, 10])


def test_constant_velocity() -> None:
    m = _mob({"kind": "constant_velocity", "speed": 2.0, "heading": 90.0, "climb": 0.5})
    assert m.position(10.0).tolist() == pytest.approx([0, 20, 15])
    assert m.heading(0.0) == pytest.approx(math.pi / 2)


def test_random_waypoint_in_box_at_bounded_speed() -> None:
    cfg = {
        "kind": "random_waypoint",
        "box": [0, 0, 50, 20],
        "z": [20, 40],
        "vmin": 1.0,
        "vmax": 3.0,
        "pause_max": 2.0,
    }
    m = _mob(cfg, origin=(10.0, 10.0, 30.0))
    t = np.arange(0, 2000, 0.5)
    pos = np.array([m.position(x) for x in t])
    assert pos[0].tolist() == [10.0, 10.0, 30.0]
    assert (pos[:, 0] >= 0).all() and (pos[:, 0] <= 50).all()
    assert (pos[:, 1] >= 0).all() and (pos[:, 1] <= 20).all()
    assert (pos[:, 2] >= 20).all() and (pos[:, 2] <= 40).all()
    speed = np.linalg.norm(np.diff(pos, axis=0), axis=1) / 0.5
    assert speed.max() <= 3.0 + 1e-9
    assert (speed > 0.1).mean() > 0.5  # mostly moving, sometimes pausing
    again = _mob(cfg, origin=(10.0, 10.0, 30.0))  # same seed, query order reversed
    assert again.position(1500.0).tolist() == pos[3000].tolist()


def test_random_waypoint_rejects_zero_vmin() -> None:
    with pytest.raises(ValidationError):
        MobilityConfig.model_validate(
            {"kind": "random_waypoint", "box": [0, 0, 1, 1], "vmin": 0, "vmax": 1}
        )


def test_csv_trajectory(tmp_path: Path) -> None:
    (tmp_path / "traj.csv").write_text(
        "time,id,x,y,z\n0,d1,0,0,10\n0,d2,5,5,5\n10,d1,100,0,30\n20,d1,100,50,30\n"
    )
    m = _mob({"kind": "trajectory", "path": "traj.csv", "id": "d1"}, base=tmp_path)
    assert m.position(-1.0).tolist() == [0, 0, 10]
    assert m.position(5.0).tolist() == pytest.approx([50, 0, 20])
    assert m.position(15.0).tolist() == pytest.approx([100, 25, 30])
    assert m.position(99.0).tolist() == [100, 50, 30]
    assert m.heading(15.0) == pytest.approx(math.pi / 2)


@pytest.mark.parametrize(
    ("text", "line"),
    [
        ("t,id,x,y,z\n", 1),
        ("time,id,x,y,z\n0,d,1,2\n", 2),
        ("time,id,x,y,z\n0,d,1,2,3\n1,d,a,2,3\n", 3),
        ("time,id,x,y,z\n5,d,1,2,3\n1,d,1,2,3\n", 3),
    ],
)
def test_csv_errors_name_the_line(tmp_path: Path, text: str, line: int) -> None:
    (tmp_path / "bad.csv").write_text(text)
    with pytest.raises(InputError) as err:
        _mob({"kind": "trajectory", "path": "bad.csv"}, base=tmp_path)
    assert err.value.line == line and "bad.csv" in str(err.value)
