"""Running trackers on MOT15 public detections with synthetic appearance (test helper)."""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from analysis.evaluate import evaluate_sequence
from analysis.motio import read_mot_file, read_seqinfo
from tests.trackers.synthetic_appearance import features_for_sequence
from trackers import Detections, make_tracker


@lru_cache(maxsize=8)
def load_sequence(root: Path, name: str) -> tuple[np.ndarray, list[Detections], float]:
    """Ground truth, per-frame detections (features seeded by 0) and frame interval (s)."""
    seq = root / name
    det = read_mot_file(seq / "det" / "det.txt")
    gt = read_mot_file(seq / "gt" / "gt.txt")
    info = read_seqinfo(seq / "seqinfo.ini")
    feats, kps = features_for_sequence(gt, det, np.random.default_rng(0))
    n_frames = int(info["seqLength"])
    frame = det[:, 0].astype(np.int64)
    frames = []
    for f in range(1, n_frames + 1):
        m = frame == f
        frames.append(Detections(det[m, 2:6], det[m, 6], feats[m], kps[m]))
    return gt, frames, 1.0 / float(info["frameRate"])


def score(root: Path, name: str, tracker: str, seed: int = 0, **params) -> dict[str, float]:
    """Metrics of ``tracker`` on sequence ``name`` (IoU 0.5)."""
    gt, frames, dt = load_sequence(root, name)
    trk = make_tracker(tracker, params, rng=np.random.default_rng(seed))
    rows = []
    for f, dets in enumerate(frames, start=1):
        out = trk.step(dets, dt)
        rows += [[f, i, *b, 1, -1, -1, -1] for i, b in zip(out.track_ids, out.boxes, strict=True)]
    return evaluate_sequence(gt, np.array(rows, dtype=np.float64).reshape(-1, 10))
