"""``simnet render RUN_DIR``: one annotated video per camera with one frame per simulated frame."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

SYNTHETIC = """
name: tiny
seed: 3
duration: 4
world: {kind: walkers, region: [0, 0, 20, 15], n_walkers: 6}
sensors:
  - id: mast
    platform: {kind: mast, pose: {x: -3, y: 7.5, z: 5, yaw: 0, pitch: -20}}
    camera: {fps: 5, width: 320, height: 240, hfov: 70}
  - id: drone
    platform:
      kind: drone
      pose: {x: 10, y: -4, z: 8, yaw: 90, pitch: -35}
      mobility: {kind: constant_velocity, speed: 1.0, heading: 0}
    camera: {fps: 4, width: 256, height: 192, hfov: 80, offset: 0.1}
tracker: {id: sort}
output: {world_rate: 4}
"""

DATASET = """
name: campus
seed: 1
duration: 1.0
world: {kind: dataset, sequence: mot15/TUD-Campus}
sensors:
  - id: left
    source: {detections: det, split: {count: 2, index: 0}}
  - id: right
    source: {detections: det, split: {count: 2, index: 1}}
tracker: {id: sort}
"""


def _simulate(tmp_path: Path, text: str, name: str) -> Path:
    from simnet.runner import execute
    from simnet.scenario import load_scenario

    scenario = tmp_path / f"{name}.yaml"
    scenario.write_text(text, encoding="utf-8")
    _, _, folder = execute(load_scenario(scenario), tmp_path / name)
    return folder


def _read_video(cv2, path: Path) -> list[np.ndarray]:
    cap = cv2.VideoCapture(str(path))
    frames = []
    while True:
        ok, img = cap.read()
        if not ok:
            break
        frames.append(img)
    cap.release()
    return frames


@pytest.fixture(scope="module")
def synthetic_run(tmp_path_factory) -> Path:
    return _simulate(tmp_path_factory.mktemp("render"), SYNTHETIC, "tiny")


def test_one_video_frame_per_simulated_frame(synthetic_run: Path, cv2_mod, capsys) -> None:
    import json

    from simnet.cli import main

    assert main(["render", str(synthetic_run)]) == 0
    stats = json.loads((synthetic_run / "manifest.json").read_text())["node_stats"]
    # mast: 5 fps over 4 s = 20 frames; drone: 4 fps from t = 0.1 s -> t = 0.1 … 3.85, 16 frames
    expected = {"mast": (20, (320, 240)), "drone": (16, (256, 192))}
    for cam, (n, size) in expected.items():
        assert stats[cam]["frames"] + stats[cam]["down_frames"] == n
        frames = _read_video(cv2_mod, synthetic_run / "video" / f"{cam}.mp4")
        assert len(frames) == n
        assert all(f.shape == (size[1], size[0], 3) for f in frames)
    printed = capsys.readouterr().out
    assert "mast: " in printed and "drone: " in printed


def test_rendered_people_sit_in_their_truth_boxes(synthetic_run: Path, cv2_mod) -> None:
    """Without annotations, the figures' pixels lie inside the frame's truth boxes (grown by
    2 px): measured 0.8 % (mast) and 1.5 % (drone) outside, from swinging limbs."""
    import pandas as pd

    from simnet.vision.render.palette import Palette
    from simnet.vision.render.runs import RunFolder
    from simnet.vision.render.scene import ground_background, render_view

    run = RunFolder(synthetic_run)
    truth = pd.read_parquet(synthetic_run / "truth.parquet")
    for cam in run.cameras():
        poses = run.poses(cam, run.frame_times(cam))
        people = run.people(cam, poses)
        rows = truth[truth["camera"] == cam.id]
        drawn = outside = 0
        for k, ppl in people.items():
            bg = ground_background(poses[k - 1], cam.intr)
            changed = (render_view(ppl, poses[k - 1], cam.intr, Palette(run.seed), bg) != bg).any(
                axis=2
            )
            inside = np.zeros_like(changed)
            for b in rows[rows["frame"] == k][["left", "top", "width", "height"]].to_numpy():
                x0, y0 = int(np.floor(b[0])) - 2, int(np.floor(b[1])) - 2
                x1, y1 = int(np.ceil(b[0] + b[2])) + 2, int(np.ceil(b[1] + b[3])) + 2
                inside[max(y0, 0) : y1, max(x0, 0) : x1] = True
            drawn += changed.sum()
            outside += (changed & ~inside).sum()
        assert len(people) >= 10 and drawn > 1000
        assert outside <= 0.025 * drawn, (cam.id, outside / drawn)


def test_dataset_run_shows_the_recorded_frames(tmp_path: Path, mot15_dir: Path, cv2_mod) -> None:
    from simnet.vision.frames import open_frames
    from simnet.vision.render.video import render_run

    folder = _simulate(tmp_path, DATASET, "campus")
    videos = render_run(folder, truth=True)
    source = open_frames(mot15_dir / "TUD-Campus").read(10)
    for cam, x0 in (("left", 0), ("right", 320)):
        frames = _read_video(cv2_mod, videos[cam])
        assert len(frames) == 25  # 1 s of a 25 fps recording
        assert frames[9].shape == (480, 320, 3)
        # bottom rows carry no annotation here: they match the source (up to compression)
        diff = np.abs(frames[9][-40:].astype(int) - source[-40:, x0 : x0 + 320].astype(int))
        assert diff.mean() < 6.0


def test_unknown_camera_and_missing_folder_are_input_errors(
    synthetic_run: Path, tmp_path: Path, cv2_mod, capsys
) -> None:
    from simnet.cli import main

    assert main(["render", str(synthetic_run), "--camera", "nope"]) == 2
    assert "no camera 'nope' in this run (cameras: mast, drone)" in capsys.readouterr().err
    assert main(["render", str(tmp_path / "absent")]) == 2
    assert "absent: run folder not found" in capsys.readouterr().err
