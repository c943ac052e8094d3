"""A short end-to-end run with moving platforms tracking on the ground, and one without."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import yaml

from simnet.fusion.messages import GalleryMessage
from simnet.runner import execute
from simnet.scenario import load_scenario


def _scenario(moving: bool, policy: str = "orientation") -> dict:
    drone = {
        "kind": "drone",
        "pose": {"x": 10, "y": -4, "z": 12, "yaw": 90, "pitch": -45},
    }
    if moving:
        drone["mobility"] = {"kind": "waypoints", "waypoints": [[14, -4], [10, -4]], "speed": 1.0}
    sensors = [
        {
            "id": f"d{i}",
            "platform": {**drone, "pose": {**drone["pose"], "x": 6 + 8 * i}},
            "camera": {"fps": 5, "width": 640, "height": 480, "hfov": 80},
        }
        for i in range(2)
    ]
    return {
        "name": "g",
        "seed": 1,
        "duration": 6.0,
        "world": {"kind": "walkers", "region": [0, 0, 25, 15], "n_walkers": 8},
        "sensors": sensors,
        "network": {"topology": {"kind": "full"}},
        "tracker": {"id": "appearance", "params": {"min_hits": 2}},
        "fusion": {
            "policy": policy,
            "period_frames": 5,
            "min_track_features": 2,
            "position_gating": True,
        },
    }


def _run(tmp_path: Path, data: dict) -> tuple[dict, Path]:
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(data), encoding="utf-8")
    _, metrics, folder = execute(load_scenario(f), tmp_path / "run")
    return metrics, folder


def test_moving_platforms_track_on_the_ground_and_share_positions(tmp_path: Path) -> None:
    metrics, folder = _run(tmp_path, _scenario(moving=True, policy="positions"))
    ground = pd.read_parquet(folder / "ground.parquet")
    assert len(ground) > 0 and set(ground["camera"]) == {"d0", "d1"}
    section = json.loads((folder / "metrics.json").read_text())["ground"]
    assert section["threshold_m"] == 1.0 and set(section["cameras"]) <= {"d0", "d1"}
    assert set(section["dropped"]) == {"d0", "d1"}
    plat = pd.read_parquet(folder / "platforms.parquet")
    assert {"est_x", "est_yaw", "pitch", "roll", "est_pitch", "est_roll"} <= set(plat.columns)
    assert (plat["est_x"] != plat["x"]).any()  # drones have the default pose error
    msgs = pd.read_parquet(folder / "messages.parquet")
    gallery = msgs[msgs["kind"] == "gallery"]
    assert len(gallery) > 0
    assert metrics["policy"] == "positions"


def test_fixed_platforms_write_no_ground_outputs(tmp_path: Path) -> None:
    data = _scenario(moving=False)
    data["tracker"] = {"id": "sort", "params": {"min_hits": 2}}  # auto frame: image on masts
    data["fusion"]["position_gating"] = False
    metrics, folder = _run(tmp_path, data)
    assert not (folder / "ground.parquet").exists()
    assert "ground" not in metrics


def test_gallery_messages_carry_ground_states() -> None:
    # the decoded form a receiver sees (encode/decode round trip of the new block)
    import numpy as np

    g = np.array([[1.0, 2.0, 0.5, 0.0, 0.04, 0.0, 0.04]])
    msg = GalleryMessage(
        0,
        1,
        2.0,
        np.array([1]),
        np.array([1]),
        np.zeros(1),
        np.ones(1),
        np.zeros((1, 4), np.float32),
        np.zeros((1, 0), np.int64),
        np.zeros((1, 0, 0), np.float32),
        ground=g,
    )
    back = GalleryMessage.decode(msg.encode())
    assert back.ground is not None and back.ground[0, 0] == 1.0


def test_a_tracker_without_ground_variant_is_a_located_error(tmp_path: Path) -> None:
    import pytest

    from simnet.errors import InputError

    data = _scenario(moving=True)
    data["tracker"] = {"id": "none", "frame": "ground"}
    f = tmp_path / "s.yaml"
    f.write_text(yaml.safe_dump(data), encoding="utf-8")
    with pytest.raises(InputError, match=r"tracker\.frame: tracker 'none' has no ground-frame"):
        load_scenario(f)
    data["tracker"] = {"id": "sort", "frame": "ground", "params": {"iou_threshold": 0.3}}
    f.write_text(yaml.safe_dump(data), encoding="utf-8")
    with pytest.raises(InputError, match=r"tracker\.params\.iou_threshold"):
        load_scenario(f)
