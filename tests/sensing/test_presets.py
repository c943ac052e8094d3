"""Calibrated appearance presets: every shipped scenario uses one, and a preset resolves."""

from __future__ import annotations

from pathlib import Path

import pytest

from simnet.scenario import load_scenario
from simnet.sensing.calibrated import KEYPOINT_KEYS, PRESET_WORLD_KEYS, PRESETS, SENSOR_KEYS

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
SHIPPED = (
    "quickstart",
    "walkway3",
    "campus",
    "drone_swarm",
    "plaza_overlap",
    "virtual_pets09",
    "virtual_tud_stadtmitte",
    "paper_single_pets09",
    "paper_single_adl_rundle8",
    "paper_single_venice2",
    "image_pets09",
    "image_tud_campus",
    "image_tud_stadtmitte",
)


def test_the_list_is_every_shipped_scenario() -> None:
    assert set(SHIPPED) == {f.stem for f in SCENARIOS.glob("*.yaml")}


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_scenario_loads_a_calibrated_preset(name: str) -> None:
    sc = load_scenario(SCENARIOS / f"{name}.yaml").scenario
    looks = sc.world.appearance
    assert looks.preset in PRESETS, "a named calibrated preset, never hand-set looks"
    values = PRESETS[looks.preset]
    resolved = looks.model_dump()
    assert {k: resolved[k] for k in PRESET_WORLD_KEYS} == {k: values[k] for k in PRESET_WORLD_KEYS}
    for sensor in sc.sensors:
        for key in SENSOR_KEYS:
            assert getattr(sensor.appearance, key) == values[key], (sensor.id, key)
        for key in KEYPOINT_KEYS:
            assert getattr(sensor.keypoints, key) == values[key], (sensor.id, key)


def _scenario(tmp_path: Path, world_looks: str, sensor_looks: str = "") -> Path:
    text = f"""name: t
duration: 1
world: {{kind: walkers, appearance: {world_looks}}}
sensors:
  - {{id: a{sensor_looks}}}
  - {{id: b}}
"""
    path = tmp_path / "t.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def test_keys_beside_a_preset_override_it(tmp_path: Path) -> None:
    path = _scenario(tmp_path, "{preset: pets-cnn, drift: 0.25}", ", appearance: {noise: 0.4}")
    sc = load_scenario(path).scenario
    pets = PRESETS["pets-cnn"]
    assert sc.world.appearance.drift == 0.25
    assert sc.world.appearance.separability == pets["separability"]
    assert sc.sensors[0].appearance.noise == 0.4  # given: kept
    assert sc.sensors[1].appearance.noise == pets["noise"]  # not given: the preset's
    assert sc.sensors[1].appearance.camera_shift == 0.1  # not a preset key: the default
    assert sc.sensors[1].keypoints.flip_back == pets["flip_back"]
    assert sc.sensors[1].keypoints.hide_covered


def test_resolved_scenario_reloads_to_the_same_values(tmp_path: Path) -> None:
    sc = load_scenario(_scenario(tmp_path, "{preset: pets-cnn}")).scenario
    again = tmp_path / "resolved.yaml"
    again.write_text(sc.resolved_yaml(), encoding="utf-8")
    assert load_scenario(again).scenario == sc


def test_without_a_preset_nothing_changes(tmp_path: Path) -> None:
    sc = load_scenario(_scenario(tmp_path, "{separability: 0.5}")).scenario
    assert sc.world.appearance.preset is None
    assert sc.world.appearance.drift == 0.0
    assert sc.sensors[1].appearance.noise == 0.2
    assert sc.sensors[1].keypoints.flip_back == 0.0 and not sc.sensors[1].keypoints.hide_covered
    assert sc.world.appearance.occlusion_mix == 0.0 and sc.world.appearance.lookalike_share == 0.0


def test_unknown_preset_is_a_located_error(tmp_path: Path) -> None:
    from simnet.errors import InputError

    with pytest.raises(InputError, match=r"world\.appearance\.preset"):
        load_scenario(_scenario(tmp_path, "{preset: pets-vit}"))
