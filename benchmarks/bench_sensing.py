"""Sensing cost per camera-frame: 8 cameras x 60 people, against the tracker step it feeds.

Sixty random-waypoint walkers in a 30 m x 20 m plaza, eight 1280 x 720 mast cameras on a
ring around it looking at its centre, so nearly everyone is in every view. Per camera-frame
the full synthetic sensor runs: projection, occlusion, detector (misses, noise, clutter,
scores), keypoints and 128-D appearance features. Figures:

- ``us_per_camera_frame``: best over repeats of the mean ``observe()`` time;
- ``stages_us``: the same split into projection + occlusion, detector, keypoints, features;
- ``people_in_view`` / ``detections``: mean per camera-frame (what the cost is for);
- ``world_us_per_frame``: advancing the world once per frame (shared by the cameras);
- ``tracker_us_per_step``: a tracker step on the detections of one camera-frame, for SORT
  and (when registered) the paper's RBPF, and ``sensing_over_tracker`` ratios (goal < 1).

Times are process CPU time (``time.process_time``), so other jobs on a shared machine
inflate them less than wall time; the ratios are the figures that compare across machines.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from pydantic import TypeAdapter

from simnet.platform import Platform, Pose
from simnet.rng import RngFactory
from simnet.sensing.camera import clip_boxes, project_people
from simnet.sensing.config import SensorConfig
from simnet.sensing.detector import run_detector
from simnet.sensing.factory import build_sensor
from simnet.sensing.keypoints import projected_keypoints
from simnet.sensing.occlusion import visible_fraction
from simnet.sensing.synthetic import SyntheticSensor
from simnet.world.base import WorldState
from simnet.world.config import WorldConfig
from simnet.world.factory import build_world
from trackers.registry import available_trackers, make_tracker
from trackers.types import Detections

N_CAMERAS = 8
N_PEOPLE = 60
FPS = 10.0


def setup(seed: int = 0) -> tuple[object, list[SyntheticSensor], list[Pose]]:
    """The world, the eight sensors and their (fixed) poses."""
    wc = TypeAdapter(WorldConfig).validate_python(
        {"kind": "walkers", "n_walkers": N_PEOPLE, "region": [0, 0, 30, 20]}
    )
    rngs = RngFactory(seed)
    world = build_world(wc, rngs, Path("."))
    sensors, poses = [], []
    for i in range(N_CAMERAS):
        a = 2 * np.pi * i / N_CAMERAS
        x, y = 15 + 24 * np.cos(a), 10 + 18 * np.sin(a)
        yaw = np.degrees(np.arctan2(10 - y, 15 - x))
        cfg = SensorConfig.model_validate(
            {
                "id": f"cam{i}",
                "platform": {"pose": {"x": x, "y": y, "z": 8, "yaw": yaw, "pitch": -18}},
                "camera": {"fps": FPS, "width": 1280, "height": 720, "hfov": 75},
                "detector": {"clutter_rate": 0.5},
            }
        )
        sensor = build_sensor(cfg, i, wc, world, rngs, Path("."))
        assert isinstance(sensor, SyntheticSensor)
        sensors.append(sensor)
        poses.append(Platform(cfg.platform, rngs(f"platform/cam{i}")).pose(0.0))
    return world, sensors, poses


def states(world: object, n_frames: int) -> tuple[list[WorldState], float]:
    """World states of ``n_frames`` frames and the mean time to advance one frame, s."""
    out = []
    start = time.process_time()
    for k in range(n_frames):
        out.append(world.state(k / FPS))  # type: ignore[attr-defined]
    return out, (time.process_time() - start) / n_frames


def time_observe(
    sensors: list[SyntheticSensor], poses: list[Pose], seq: list[WorldState]
) -> tuple[float, list[list[Detections]], float, float]:
    """Mean observe() seconds per camera-frame, the detections, people in view, dets."""
    dets: list[list[Detections]] = [[] for _ in sensors]
    in_view = n_det = 0
    start = time.process_time()
    for k, st in enumerate(seq):
        for i, (s, p) in enumerate(zip(sensors, poses, strict=True)):
            obs = s.observe(k + 1, k / FPS, p, st)
            dets[i].append(obs.detections)
            in_view += len(obs.truth_ids)
            n_det += len(obs.detections)
    n = len(seq) * len(sensors)
    return (time.process_time() - start) / n, dets, in_view / n, n_det / n


def time_stages(
    sensors: list[SyntheticSensor], poses: list[Pose], seq: list[WorldState]
) -> dict[str, float]:
    """Microseconds per camera-frame of each sensing stage."""
    acc = {"projection_occlusion": 0.0, "detector": 0.0, "keypoints": 0.0, "features": 0.0}
    rng = np.random.default_rng(0)
    n = 0
    for st in seq:
        for s, p in zip(sensors, poses, strict=True):
            t0 = time.process_time()
            proj = project_people(st.xy, st.height, st.width, p, s.intr)
            vis = visible_fraction(proj.boxes, proj.depth, s.image_size, s.grid)
            boxes = clip_boxes(proj.boxes, *s.image_size)
            t1 = time.process_time()
            out = run_detector(boxes, vis, s.detector, s.image_size, rng)
            t2 = time.process_time()
            src = np.maximum(out.source, 0)
            rows = proj.index[src]
            projected_keypoints(
                st.xy[rows],
                st.heading[rows],
                st.height[rows],
                st.width[rows],
                st.heading[rows],
                vis[src],
                boxes[src, 3],
                p,
                s.intr,
                rng,
                s.keypoints,
            )
            t3 = time.process_time()
            s.appearance.features(st.ids[rows], st.heading[rows], 0)  # type: ignore[union-attr]
            t4 = time.process_time()
            acc["projection_occlusion"] += t1 - t0
            acc["detector"] += t2 - t1
            acc["keypoints"] += t3 - t2
            acc["features"] += t4 - t3
            n += 1
    return {k: round(v / n * 1e6, 1) for k, v in acc.items()}


def tracker_cost(name: str, dets: list[list[Detections]]) -> float:
    """Mean seconds of one tracker step on the recorded detections of each camera."""
    total, n = 0.0, 0
    for i, stream in enumerate(dets):
        tracker = make_tracker(name, rng=np.random.default_rng(i))
        start = time.process_time()
        for d in stream:
            tracker.step(d, 1.0 / FPS)
        total += time.process_time() - start
        n += len(stream)
    return total / n


def run(n_frames: int = 60, repeats: int = 3) -> dict:
    world, sensors, poses = setup()
    seq, world_s = states(world, n_frames)
    times, dets, in_view, n_det = [], [], 0.0, 0.0
    for _ in range(repeats):
        t, dets, in_view, n_det = time_observe(sensors, poses, seq)
        times.append(t)
    sense = float(np.min(times))
    out = {
        "cameras": N_CAMERAS,
        "people": N_PEOPLE,
        "us_per_camera_frame": round(sense * 1e6, 1),
        "us_per_frame_all_cameras": round(sense * N_CAMERAS * 1e6, 1),
        "stages_us": time_stages(sensors, poses, seq[:20]),
        "people_in_view": round(in_view, 1),
        "detections": round(n_det, 1),
        "world_us_per_frame": round(world_s * 1e6, 1),
        "tracker_us_per_step": {},
        "sensing_over_tracker": {},
    }
    names = [n for n in ("sort", "rbpf") if n in available_trackers()]
    for name in names:
        frames = dets if name == "sort" else [d[:15] for d in dets[:2]]
        cost = tracker_cost(name, frames)
        out["tracker_us_per_step"][name] = round(cost * 1e6, 1)
        out["sensing_over_tracker"][name] = round(sense / cost, 3)
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))
