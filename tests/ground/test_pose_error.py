"""Pose estimates with a GNSS + IMU error model."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.platform import Platform, PlatformConfig
from simnet.pose_error import PoseErrorConfig, PoseErrorProcess, default_pose_error, pose_sigmas
from simnet.rng import component_rng


def _drone(err: dict | None) -> PlatformConfig:
    return PlatformConfig.model_validate(
        {
            "kind": "drone",
            "pose": {"x": 0, "y": 0, "z": 18, "pitch": -55},
            "mobility": {"kind": "waypoints", "waypoints": [[10, 0], [10, 10]], "speed": 2.0},
            **({} if err is None else {"pose_error": err}),
        }
    )


def test_masts_have_zero_error_and_drones_a_default() -> None:
    mast = PlatformConfig()
    assert mast.resolved_pose_error().is_zero()
    plat = Platform(mast, component_rng(0, "p"))
    assert plat.estimated_pose(3.0) == plat.pose(3.0)
    drone = _drone(None).resolved_pose_error()
    assert drone == default_pose_error("drone")
    assert drone.bias_sigma > 0 and drone.yaw_sigma > 0


def test_zero_error_needs_no_generator() -> None:
    plat = Platform(_drone({}), component_rng(0, "p"))
    assert plat.estimated_pose(2.0) == plat.pose(2.0)


def test_error_statistics_match_the_configuration() -> None:
    """White + Gauss-Markov: total std and lag-1 correlation of the bias (5 % tolerances)."""
    cfg = PoseErrorConfig(
        gnss_sigma=0.5, bias_sigma=1.0, bias_tau=2.0, yaw_sigma=2.0, attitude_tau=0.0, rate=10
    )
    stds, corr = [], []
    for seed in range(20):
        proc = PoseErrorProcess(cfg, component_rng(seed, "err"))
        e = np.array([proc.error(k / 10) for k in range(2000)])
        stds.append(e.std(axis=0))
        assert proc._bias is not None
        knots = proc._bias._knots[:, 0]
        corr.append(np.corrcoef(knots[:-1], knots[1:])[0, 1])
    std = np.mean(stds, axis=0)
    assert std[0] == pytest.approx(np.hypot(0.5, 1.0), rel=0.05)
    assert std[3] == pytest.approx(np.radians(2.0), rel=0.05)
    assert std[4] == 0.0 and std[5] == 0.0
    assert np.mean(corr) == pytest.approx(np.exp(-0.2 / 2.0), abs=0.015)  # knots tau/10 apart
    assert pose_sigmas(cfg)[0] == pytest.approx(np.hypot(0.5, 1.0))


def test_estimate_does_not_depend_on_query_order() -> None:
    cfg = _drone({"gnss_sigma": 1.0, "yaw_sigma": 1.0})
    a = Platform(cfg, component_rng(0, "p"), error_rng=component_rng(1, "e"))
    b = Platform(cfg, component_rng(0, "p"), error_rng=component_rng(1, "e"))
    late = b.estimated_pose(7.3)
    early = [a.estimated_pose(t) for t in (0.0, 0.25, 7.3)]
    assert early[2] == late
    assert b.estimated_pose(0.25) == early[1]
    # held between grid points of the 10 Hz solution
    assert a.estimated_pose(0.21).x - a.pose(0.21).x == pytest.approx(
        a.estimated_pose(0.29).x - a.pose(0.29).x
    )


def test_time_offset_shifts_the_pose_clock() -> None:
    plat = Platform(_drone({"time_offset": 0.5}), component_rng(0, "p"))
    est, true = plat.estimated_pose(3.0), plat.pose(2.5)
    assert (est.x, est.y) == pytest.approx((true.x, true.y))
    assert est.x != pytest.approx(plat.pose(3.0).x)
