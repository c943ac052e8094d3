"""Batching the cameras' views changes no output of a run.

The same scenario runs with the engine's view batch (cameras due at one time share one
vectorised view pass) and without it (every camera computes its own view); every table must
be identical. The scenario mixes two cameras on one frame clock, one offset camera, one at
another rate, a mobile camera, clutter, and a node crash at a frame time (the crashed node's
view is computed in the batch but never used: it draws nothing). The view's relative
headings reach only the (unlogged) features and keypoints: they are checked bit for bit by
``tests/sensing/test_view_batch.py``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd
import pytest
import yaml

from simnet.engine import Simulation
from simnet.scenario import load_scenario


def _mast(sid: str, x: float, yaw: float, fps: int, offset: float = 0.0) -> dict[str, Any]:
    return {
        "id": sid,
        "platform": {"kind": "mast", "pose": {"x": x, "y": 8, "z": 5, "yaw": yaw, "pitch": -20}},
        "camera": {"fps": fps, "width": 640, "height": 480, "hfov": 75, "offset": offset},
        "detector": {"p_detect": 0.9, "clutter_rate": 0.5},
    }


SCENARIO: dict[str, Any] = {
    "name": "view_batch",
    "seed": 77,
    "duration": 3.0,
    "world": {"kind": "walkers", "region": [0, 0, 24, 16], "n_walkers": 14},
    "sensors": [
        _mast("a", -4, 0, 10),
        _mast("b", 28, 180, 10),
        _mast("c", 12, 90, 10, offset=0.05),
        _mast("d", 12, -90, 5),
        {
            "id": "e",
            "platform": {
                "kind": "drone",
                "pose": {"x": 4, "y": 2, "z": 10, "pitch": -45},
                "mobility": {"kind": "waypoints", "waypoints": [[4, 2], [20, 14]], "speed": 3.0},
                "yaw_follows_heading": True,
            },
            "camera": {"fps": 10, "width": 640, "height": 480, "hfov": 80},
        },
    ],
    "network": {
        "topology": {"kind": "full"},
        "link": {"latency": 0.01},
        "failures": {"nodes": [{"node": "b", "at": 1.0, "until": 2.0}]},
    },
    "tracker": {"id": "sort", "params": {"max_age": 5, "min_hits": 2}, "frame": "image"},
    "fusion": {"policy": "orientation", "period_frames": 10, "bins": 6},
    "output": {"world_rate": 5.0},
}


def _tables(tmp_path: Path, batched: bool, monkeypatch: pytest.MonkeyPatch) -> dict:
    path = tmp_path / f"s{int(batched)}.yaml"
    path.write_text(yaml.safe_dump(SCENARIO, sort_keys=False), encoding="utf-8")
    if not batched:
        monkeypatch.setattr(Simulation, "_view_batch", lambda self: None)
    sim = Simulation(load_scenario(path))
    assert (sim.view_batch is not None) == batched
    tables = dict(sim.run().tables)
    monkeypatch.undo()
    return tables


def test_batched_views_give_the_same_tables(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    ref = _tables(tmp_path, False, monkeypatch)
    got = _tables(tmp_path, True, monkeypatch)
    assert len(ref["truth"]) > 200 and len(ref["detections"]) > 200
    assert (ref["truth"]["camera"] == "b").any()
    for name, table in ref.items():
        pd.testing.assert_frame_equal(got[name], table, check_exact=True, obj=name)
