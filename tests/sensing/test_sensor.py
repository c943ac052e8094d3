"""The synthetic camera sensor and the sensor factory."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pydantic import TypeAdapter, ValidationError

from simnet.platform import Platform
from simnet.rng import RngFactory
from simnet.sensing.config import SensorConfig, SourceConfig
from simnet.sensing.detector import run_detector
from simnet.sensing.factory import build_sensor
from simnet.sensing.synthetic import SyntheticSensor
from simnet.world.config import WorldConfig
from simnet.world.factory import build_world

WORLD = {"kind": "walkers", "n_walkers": 30, "region": [0, 0, 30, 20]}
SENSOR = {"id": "c0", "platform": {"pose": {"x": -3, "y": 10, "z": 5, "yaw": 0, "pitch": -20}}}


def run(seed: int, frames: int = 20) -> list:
    wc = TypeAdapter(WorldConfig).validate_python(WORLD)
    rngs = RngFactory(seed)
    world = build_world(wc, rngs, Path("."))
    cfg = SensorConfig.model_validate(SENSOR)
    sensor = build_sensor(cfg, 0, wc, world, rngs, Path("."))
    platform = Platform(cfg.platform, rngs("platform/c0"))
    out = []
    for k in range(1, frames + 1):
        t = (k - 1) / sensor.fps
        out.append(sensor.observe(k, t, platform.pose(t), world.state(t)))
    return out


def test_observation_is_consistent() -> None:
    obs = run(3)
    assert any(len(o.truth_ids) > 5 for o in obs)
    for o in obs:
        d = o.detections
        n = len(d)
        assert d.features is not None and d.features.shape == (n, 128)
        assert d.keypoints is not None and d.keypoints.shape == (n, 4, 3)
        assert o.det_person.shape == (n,)
        assert set(o.det_person[o.det_person >= 0]) <= set(o.truth_ids)
        assert len(set(o.det_person[o.det_person >= 0])) == int((o.det_person >= 0).sum())
        b = o.truth_boxes
        assert (b[:, 0] >= 0).all() and (b[:, 0] + b[:, 2] <= 640 + 1e-9).all()
        assert ((o.truth_visibility >= 0) & (o.truth_visibility <= 1)).all()


def test_same_seed_same_output_other_seed_differs() -> None:
    a, b, c = run(5, 8), run(5, 8), run(6, 8)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x.detections.boxes, y.detections.boxes)
        np.testing.assert_array_equal(x.detections.features, y.detections.features)
        np.testing.assert_array_equal(x.det_person, y.det_person)
    assert any(
        len(x.detections) != len(z.detections)
        or not np.array_equal(x.detections.boxes, z.detections.boxes)
        for x, z in zip(a, c, strict=True)
    )


def test_features_of_one_person_agree_across_cameras() -> None:
    """Two sensors of one run share identity vectors (only noise and camera shift differ)."""
    wc = TypeAdapter(WorldConfig).validate_python(WORLD)
    rngs = RngFactory(1)
    world = build_world(wc, rngs, Path("."))
    sensors = [
        build_sensor(
            SensorConfig(id=f"c{i}", appearance={"noise": 0.0, "camera_shift": 0.0}),
            i,
            wc,
            world,
            rngs,
            Path("."),
        )
        for i in range(2)
    ]
    assert all(isinstance(s, SyntheticSensor) for s in sensors)
    ids, angle = np.array([4, 8]), np.array([0.5, 2.0])
    f0 = sensors[0].appearance.features(ids, angle, 0)  # type: ignore[union-attr]
    f1 = sensors[1].appearance.features(ids, angle, 1)  # type: ignore[union-attr]
    np.testing.assert_allclose(f0, f1, atol=1e-6)


def test_disabled_models_report_nothing() -> None:
    wc = TypeAdapter(WorldConfig).validate_python(WORLD)
    rngs = RngFactory(0)
    world = build_world(wc, rngs, Path("."))
    cfg = SensorConfig.model_validate(
        {**SENSOR, "keypoints": {"enabled": False}, "appearance": {"enabled": False}}
    )
    sensor = build_sensor(cfg, 0, wc, world, rngs, Path("."))
    obs = sensor.observe(1, 0.0, Platform(cfg.platform, rngs("p")).pose(0.0), world.state(0.0))
    assert obs.detections.features is None and obs.detections.keypoints is None


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"split": {"count": 3, "index": 3}}, "index must be < count"),
        ({"region": [10, 0, 5, 100]}, "right > left"),
        ({"frames": [5, 2]}, "first <= last"),
        ({"split": {"count": 2, "index": 0}, "region": [0, 0, 1, 1]}, "not both"),
    ],
)
def test_source_validation(data: dict, match: str) -> None:
    with pytest.raises(ValidationError, match=match):
        SourceConfig.model_validate(data)


def test_empty_view_fast_path_matches_general_path() -> None:
    """A camera looking away from everyone: frames without clutter take the fast path, and
    the streams (detector, keypoints, appearance) advance exactly as the general path would
    (only the detector's clutter and score draws), so later frames are unchanged."""
    wc = TypeAdapter(WorldConfig).validate_python(WORLD)
    rngs = RngFactory(9)
    world = build_world(wc, rngs, Path("."))
    away = {**SENSOR, "platform": {"pose": {"x": -3, "y": 10, "z": 5, "yaw": 180, "pitch": -20}}}
    cfg = SensorConfig.model_validate({**away, "detector": {"clutter_rate": 0.7}})
    sensor = build_sensor(cfg, 0, wc, world, rngs, Path("."))
    assert isinstance(sensor, SyntheticSensor) and sensor.appearance is not None
    platform = Platform(cfg.platform, rngs("platform/c0"))
    shadow = np.random.default_rng()
    fast = clutter = 0
    for k in range(1, 60):
        t = (k - 1) / sensor.fps
        shadow.bit_generator.state = sensor.rng.bit_generator.state
        kp, app = sensor.kp_rng.bit_generator.state, sensor.appearance.rng.bit_generator.state
        obs = sensor.observe(k, t, platform.pose(t), world.state(t))
        assert len(obs.truth_ids) == 0
        if len(obs.detections) == 0:
            fast += 1
            run_detector(np.zeros((0, 4)), np.zeros(0), sensor.detector, sensor.image_size, shadow)
            assert shadow.bit_generator.state == sensor.rng.bit_generator.state
            assert sensor.kp_rng.bit_generator.state == kp
            assert sensor.appearance.rng.bit_generator.state == app
            assert obs.detections.features is not None
            assert obs.detections.features.shape == (0, sensor.appearance.dim)
            assert obs.detections.keypoints is not None and obs.detections.keypoints.shape == (
                0,
                4,
                3,
            )
        else:
            clutter += 1
            assert (obs.det_person == -1).all()
    assert fast > 10 and clutter > 10
