"""Speed of the image path (needs the vision extra), per crop or per frame, in one process.

Figures (wall time on this machine, and as a ratio to the cost of cropping one 64 x 128 box
out of a 640 x 480 frame with :func:`simnet.vision.crops.crop_boxes`, measured first):

- ``color_hist_us_per_crop``: the color-hist embedder on batches of 64 crops;
- ``cnn_us_per_crop``: the project's CNN (default size, untrained) on batches of 64, one
  torch thread;
- ``pose_ms_per_crop``: BlazePose (mediapipe 0.10.14) on one box, 25 % margin;
- ``render_ms_per_frame``: a 640 x 480 synthetic view with 20 walking people drawn over a
  precomputed background, and ``background_ms``: the background itself;
- ``video_decode_ms_per_frame``: decoding TUD-Stadtmitte.mp4 (when the data is present).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def _best(fn, repeat: int = 3, number: int = 1) -> float:  # type: ignore[no-untyped-def]
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - start) / number)
    return best


def run() -> dict:
    import torch

    from simnet.platform import Pose
    from simnet.sensing.camera import Intrinsics
    from simnet.vision.crops import crop_boxes
    from simnet.vision.embedders.cnn import CnnConfig, build_network
    from simnet.vision.embedders.color_hist import ColorHistEmbedder
    from simnet.vision.embedders.torch_embedder import TorchEmbedder
    from simnet.vision.pose import PoseEstimator
    from simnet.vision.render.palette import Palette
    from simnet.vision.render.scene import People, ground_background, render_view

    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    frame = rng.integers(0, 255, (480, 640, 3), dtype=np.uint8)
    box = np.array([[300.0, 150.0, 60.0, 150.0]])
    crop_s = _best(lambda: crop_boxes(frame, box, (64, 128)), number=200)
    crops = rng.integers(0, 255, (64, 128, 64, 3), dtype=np.uint8)
    hist = ColorHistEmbedder(input_size=(64, 128))
    hist_s = _best(lambda: hist.embed(crops)) / len(crops)
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(0)
        net = TorchEmbedder(build_network(CnnConfig()), (64, 128), {})
    cnn_s = _best(lambda: net.embed(crops)) / len(crops)
    pose = PoseEstimator()
    pose.keypoints(frame, box)  # build the graph
    pose_s = _best(lambda: pose.keypoints(frame, box), number=5)
    pose.close()
    intr = Intrinsics.from_fov(640, 480, np.radians(70.0))
    cam = Pose(0.0, 0.0, 6.0, 0.0, np.radians(-22.0), 0.0)
    bg_s = _best(lambda: ground_background(cam, intr))
    bg = ground_background(cam, intr)
    n = 20
    people = People(
        np.arange(1, n + 1), np.column_stack([rng.uniform(6, 30, n), rng.uniform(-8, 8, n)]),
        rng.uniform(-np.pi, np.pi, n), np.full(n, 1.75), np.full(n, 0.5), rng.uniform(0, 6, n),
    )  # fmt: skip
    palette = Palette(0)
    render_s = _best(lambda: render_view(people, cam, intr, palette, bg), number=10)
    out = {
        "crop_us": round(crop_s * 1e6, 1),
        "color_hist_us_per_crop": round(hist_s * 1e6, 1),
        "color_hist_ratio": round(hist_s / crop_s, 2),
        "cnn_us_per_crop": round(cnn_s * 1e6, 1),
        "cnn_ratio": round(cnn_s / crop_s, 1),
        "pose_ms_per_crop": round(pose_s * 1e3, 2),
        "pose_ratio": round(pose_s / crop_s, 1),
        "background_ms": round(bg_s * 1e3, 2),
        "render_ms_per_frame": round(render_s * 1e3, 2),
        "render_ratio": round(render_s / crop_s, 1),
    }
    data = Path(os.environ.get("SIMNET_DATA", REPO.parent / "shared" / "data"))
    video = data / "mot15" / "TUD-Stadtmitte"
    if video.is_dir():
        from simnet.vision.frames import open_frames

        def decode() -> None:
            frames = open_frames(video)
            for _ in frames.iter_frames(range(1, 51)):
                pass
            frames.close()

        decode_s = _best(decode, repeat=2) / 50
        out["video_decode_ms_per_frame"] = round(decode_s * 1e3, 2)
    return out


if __name__ == "__main__":
    import json
    import sys

    sys.path.insert(0, str(REPO))
    print(json.dumps(run(), indent=2))
