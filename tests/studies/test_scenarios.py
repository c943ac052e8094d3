"""The scenario library: every file validates, every scenario runs shortened, sweeps expand."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from simnet.runner import execute
from simnet.scenario import load_scenario
from simnet.sweep.expand import expand_sweep

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
FILES = sorted(SCENARIOS.glob("*.yaml"))
SWEEPS = sorted((SCENARIOS / "sweeps").glob("*.yaml"))
DATASET = {"paper_single_pets09", "paper_single_adl_rundle8", "paper_single_venice2"}
DATASET |= {"virtual_tud_stadtmitte", "virtual_pets09"}
IMAGE = {"image_pets09", "image_tud_campus", "image_tud_stadtmitte"}
"""Replays with real appearance: shortened runs skip BlazePose (minutes per sequence on CI)."""
DATASET |= IMAGE
SHORT = {"campus": 6.0, "walkway3": 10.0, "drone_swarm": 3.0}
"""Simulated seconds of the shortened runs (default 2 s)."""


def _uses_data(file: Path) -> bool:
    return file.stem in DATASET


def test_library_is_complete() -> None:
    names = {f.stem for f in FILES}
    assert {"quickstart", "walkway3", "campus", "drone_swarm"} | DATASET <= names
    sweeps = {f.stem for f in SWEEPS}
    assert {"bandwidth", "dropout_topology", "latency", "scaling_nodes", "paper_single"} <= sweeps


@pytest.mark.parametrize("file", FILES, ids=lambda f: f.stem)
def test_scenario_has_header_and_validates(file: Path, request: pytest.FixtureRequest) -> None:
    first = file.read_text(encoding="utf-8").splitlines()[0]
    assert first.startswith(f"# {file.stem} — "), "a comment header naming the scenario"
    if _uses_data(file):
        request.getfixturevalue("data_root")
    loaded = load_scenario(file)
    assert loaded.scenario.name == file.stem


@pytest.mark.parametrize("file", FILES, ids=lambda f: f.stem)
def test_scenario_runs_shortened(
    file: Path, tmp_path: Path, request: pytest.FixtureRequest
) -> None:
    if _uses_data(file):
        request.getfixturevalue("data_root")
    duration = SHORT.get(file.stem, 2.0)
    sets = [f"duration={duration}"]
    if file.stem in IMAGE:
        pytest.importorskip("cv2")  # the vision extra (installed in CI)
        sets += ["sensors[0].appearance.pose=false", f"sensors[0].appearance.cache={tmp_path}"]
    loaded = load_scenario(file, sets)
    result, metrics, folder = execute(loaded, tmp_path / "run")
    n = len(loaded.scenario.sensors)
    ids = {s.id for s in loaded.scenario.sensors}
    assert metrics["cameras"] and set(metrics["cameras"]) <= ids  # cameras that saw someone
    assert len(result.tables["detections"]) > 0, "every scenario sees people within seconds"
    written = json.loads((folder / "metrics.json").read_text())
    assert written["multicam"]["Cameras"] == len(metrics["cameras"]) <= n
    times = result.tables["detections"]["time"]
    assert times.max() < duration


@pytest.mark.parametrize("file", SWEEPS, ids=lambda f: f.stem)
def test_sweep_expands_with_five_seeds(file: Path) -> None:
    plan = expand_sweep(file)
    seeds = {r.seed for r in plan.runs}
    if file.stem != "quickstart_loss":
        assert len(seeds) >= 5
    settings = {(*sorted((k, str(v)) for k, v in r.params.items()), r.variant) for r in plan.runs}
    assert len(plan.runs) == len(settings) * len(seeds)
