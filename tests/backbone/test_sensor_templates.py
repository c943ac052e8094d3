"""``sensors: {count, id_format, template, placement}``: generated sensors and their errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from simnet.cli import main
from simnet.scenario import load_scenario

TEMPLATE = """name: swarm
seed: 21
duration: 5
world: {kind: walkers, n_walkers: 0}
sensors:
  count: 40
  id_format: "drone{index:03d}"
  template:
    platform:
      kind: drone
      pose: {z: 30, pitch: -55}
      mobility: {kind: random_waypoint, box: [0, 0, 500, 400], vmin: 2, vmax: 10}
    camera: {fps: 10, width: 960, height: 720}
  placement: {box: [0, 0, 500, 400]}
"""


def _write(tmp_path: Path, text: str, name: str = "swarm.yaml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_template_expands_to_sensors(tmp_path: Path) -> None:
    sc = load_scenario(_write(tmp_path, TEMPLATE)).scenario
    assert [s.id for s in sc.sensors] == [f"drone{i:03d}" for i in range(40)]
    xy = np.array([(s.platform.pose.x, s.platform.pose.y) for s in sc.sensors])
    assert (xy[:, 0] >= 0).all() and (xy[:, 0] < 500).all()
    assert (xy[:, 1] >= 0).all() and (xy[:, 1] < 400).all()
    assert len(np.unique(xy, axis=0)) == 40
    assert all(s.camera.fps == 10 and s.platform.pose.z == 30 for s in sc.sensors)
    # same seed, same swarm; another seed, other positions
    again = load_scenario(_write(tmp_path, TEMPLATE, "again.yaml")).scenario
    assert again.resolved_yaml().replace("again", "swarm") == sc.resolved_yaml()
    other = load_scenario(_write(tmp_path, TEMPLATE.replace("seed: 21", "seed: 22"))).scenario
    assert other.sensors[0].platform.pose.x != sc.sensors[0].platform.pose.x


def test_template_equals_the_explicit_list(tmp_path: Path) -> None:
    """The resolved scenario of a template, loaded again as a list, is the same scenario."""
    sc = load_scenario(_write(tmp_path, TEMPLATE)).scenario
    explicit = _write(tmp_path, sc.resolved_yaml(), "explicit.yaml")
    assert load_scenario(explicit).scenario == sc
    assert isinstance(yaml.safe_load(explicit.read_text())["sensors"], list)


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (
            ("camera: {fps: 10,", "camera: {fps: 0,"),
            "bad.yaml:13: sensors.template.camera.fps: must be greater than 0 (got 0)",
        ),
        (("count: 40", "count: 0"), "bad.yaml:6: sensors.count: must be an integer in 1..100000"),
        (
            ('id_format: "drone{index:03d}"', 'id_format: "same"'),
            "bad.yaml:7: sensors.id_format: duplicate sensor id 'same' (first used by sensors[0])",
        ),
        (
            ("placement: {box: [0, 0, 500, 400]}", "placement: {box: [0, 0, -1, 400]}"),
            "bad.yaml:14: sensors.placement.box: needs xmax > xmin and ymax > ymin",
        ),
        (
            ("  count: 40", "  cuont: 40"),
            "bad.yaml:6: sensors.cuont: unknown key 'cuont' in a "
            "sensor template (expected count, id_format, template, placement)",
        ),
    ],
)
def test_template_errors_name_the_template_key(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], change: tuple[str, str], message: str
) -> None:
    path = _write(tmp_path, TEMPLATE.replace(*change), "bad.yaml")
    assert main(["validate", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith(message), err
