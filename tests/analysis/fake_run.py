"""A tiny synthetic run folder in the run-output format (no engine needed)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

CAMERAS = (("cam0", -5.0, 5.0, 0.0), ("cam1", 15.0, 5.0, 180.0))


def _scenario(seed: int, policy: str, loss: float) -> dict:
    sensors = [
        {
            "id": cam,
            "platform": {
                "kind": "mast",
                "pose": {"x": x, "y": y, "z": 5.0, "yaw": yaw, "pitch": -25.0, "roll": 0.0},
            },
            "camera": {"fps": 10.0, "width": 640, "height": 480, "hfov": 70.0},
        }
        for cam, x, y, yaw in CAMERAS
    ]
    return {
        "name": "fake",
        "seed": seed,
        "duration": 2.0,
        "world": {"kind": "walkers", "region": [0.0, 0.0, 10.0, 10.0]},
        "sensors": sensors,
        "network": {
            "topology": {"kind": "ring"},
            "link": {"latency": 0.02, "loss": {"kind": "bernoulli", "p": loss}},
        },
        "fusion": {"policy": policy, "period_frames": 5},
    }


def make_run(
    folder: Path, seed: int = 0, policy: str = "orientation", loss: float = 0.0, n_frames: int = 20
) -> Path:
    """Write a run folder: 3 walkers seen by 2 cameras, tracks with some identity errors.

    With ``policy="orientation"`` the cameras agree on global ids; with any other policy the
    second camera keeps its own ids (unfused); ``loss`` is the probability that a frame's
    track of person 3 gets a wrong global id in the second camera.
    """
    rng = np.random.default_rng(seed)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "scenario.yaml").write_text(yaml.safe_dump(_scenario(seed, policy, loss)))
    world, truth, tracks = [], [], []
    for f in range(1, n_frames + 1):
        t = (f - 1) / 10.0
        for p in (1, 2, 3):
            x, y = 1.0 + 0.3 * f, 2.0 * p + 0.1 * np.sin(f / 3)
            world.append({"time": t, "person_id": p, "x": x, "y": y, "heading": 0.0})
            for node, (cam, *_rest) in enumerate(CAMERAS):
                box = {
                    "left": 40.0 + 120 * p + 4 * f * (1 - 2 * node),
                    "top": 100.0,
                    "width": 40.0,
                    "height": 100.0,
                }
                truth.append(
                    {
                        "camera": cam,
                        "frame": f,
                        "time": t,
                        "person_id": p,
                        **box,
                        "visibility": 1.0,
                        "x": x,
                        "y": y,
                    }
                )
                if rng.random() < 0.1:
                    continue  # a miss
                noisy = {k: v + rng.normal(0, 2.0) for k, v in box.items()}
                fused = policy == "orientation" and not (
                    p == 3 and node == 1 and rng.random() < loss
                )
                gid = p if fused or node == 0 else 1_000_000 + p
                tracks.append(
                    {"camera": cam, "frame": f, "time": t, "track_id": p, "global_id": gid, **noisy}
                )
    messages = []
    for k, t in enumerate(np.arange(0.5, 2.0, 0.5)):
        for src, dst in (("cam0", "cam1"), ("cam1", "cam0")):
            lost = rng.random() < loss
            messages.append(
                {
                    "id": k,
                    "src": src,
                    "dst": dst,
                    "kind": "gallery",
                    "bytes": 2000 if policy == "orientation" else 500,
                    "hops": 1,
                    "sent_at": t,
                    "delivered_at": np.nan if lost else t + 0.02,
                    "dropped_reason": "loss" if lost else "",
                }
            )
    platforms = [
        {"time": 0.0, "sensor": cam, "x": x, "y": y, "z": 5.0, "yaw": float(yaw)}
        for cam, x, y, yaw in CAMERAS
    ]
    for name, rows in (
        ("world", world),
        ("truth", truth),
        ("tracks", tracks),
        ("messages", messages),
        ("platforms", platforms),
    ):
        pd.DataFrame(rows).to_parquet(folder / f"{name}.parquet")
    (folder / "manifest.json").write_text(json.dumps({"seed": seed, "wall_time_s": 0.1}))
    return folder
