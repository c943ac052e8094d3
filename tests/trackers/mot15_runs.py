"""Running trackers on MOT15 public detections with the simulator's appearance (test helper).

Each sequence is replayed by :func:`simnet.sensing.replay.replay_sequence` on its public
detections (``det/det.txt``): every detection gets the appearance feature and keypoints of
the ground-truth identity behind it (one-to-one IoU matching; clutter otherwise) from the
appearance model calibrated to a CNN's features of real PETS09-S2L1 crops
(:data:`simnet.sensing.calibrated.CALIBRATED_PETS_CNN`), seeded by 0.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from analysis.evaluate import evaluate_sequence
from analysis.motio import read_mot_file
from simnet.sensing.calibrated import CALIBRATED_PETS_CNN
from simnet.sensing.replay import iter_frames, replay_sequence
from trackers import Detections, make_tracker


@lru_cache(maxsize=8)
def load_sequence(root: Path, name: str) -> tuple[np.ndarray, list[Detections], float]:
    """Ground truth, per-frame detections (appearance seeded by 0) and frame interval (s)."""
    sensor = replay_sequence(root / name, seed=0, detections="det", appearance=CALIBRATED_PETS_CNN)
    frames = [obs.detections for _, obs in iter_frames(sensor)]
    gt = read_mot_file(root / name / "gt" / "gt.txt")
    return gt, frames, 1.0 / sensor.fps


def score(root: Path, name: str, tracker: str, seed: int = 0, **params) -> dict[str, float]:
    """Metrics of ``tracker`` on sequence ``name`` (IoU 0.5)."""
    gt, frames, dt = load_sequence(root, name)
    trk = make_tracker(tracker, params, rng=np.random.default_rng(seed))
    rows = []
    for f, dets in enumerate(frames, start=1):
        out = trk.step(dets, dt)
        rows += [[f, i, *b, 1, -1, -1, -1] for i, b in zip(out.track_ids, out.boxes, strict=True)]
    return evaluate_sequence(gt, np.array(rows, dtype=np.float64).reshape(-1, 10))
