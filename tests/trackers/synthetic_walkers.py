"""A clean synthetic sequence: well-separated walkers with known identities (test helper)."""

from __future__ import annotations

import numpy as np

from tests.trackers.synthetic_keypoints import synthetic_keypoints
from trackers.types import Detections


def walkers_sequence(
    n_walkers: int,
    n_frames: int,
    rng: np.random.Generator,
    p_detect: float = 0.95,
    box_noise: float = 1.5,
    dim: int = 32,
    feature_noise: float = 0.1,
) -> tuple[np.ndarray, list[Detections]]:
    """Walkers on separate horizontal lanes of a 1920×1080 image, 40×100 px boxes.

    Each walker moves at a constant 3–8 px/frame (left or right, wrapping at the image
    border is avoided by choosing the start), is detected with probability ``p_detect``
    with Gaussian box noise ``box_noise`` px, and has a unit identity feature plus noise.

    Returns
    -------
    gt : ndarray, shape (m, 10)
        MOTChallenge ground-truth rows (1-based frames and ids).
    frames : list of Detections
        One per frame, with features and keypoints.
    """
    lanes = 60.0 + 200.0 * np.arange(n_walkers)
    speed = rng.uniform(3.0, 8.0, n_walkers) * rng.choice([-1.0, 1.0], n_walkers)
    start = np.where(speed > 0, 50.0, 1920.0 - 90.0 - 50.0)
    ident = rng.normal(size=(n_walkers, dim))
    ident /= np.linalg.norm(ident, axis=1, keepdims=True)
    gt_rows, frames = [], []
    for f in range(n_frames):
        x = start + speed * f
        boxes = np.stack([x, lanes, np.full(n_walkers, 40.0), np.full(n_walkers, 100.0)], 1)
        gt_rows += [[f + 1, i + 1, *boxes[i], 1, -1, -1, -1] for i in range(n_walkers)]
        seen = rng.random(n_walkers) < p_detect
        det = boxes[seen] + rng.normal(0.0, box_noise, (seen.sum(), 4))
        feats = ident[seen] + feature_noise * rng.normal(size=(seen.sum(), dim)) / np.sqrt(dim)
        feats /= np.linalg.norm(feats, axis=1, keepdims=True)
        s2t = np.where(speed[seen] > 0, 0.5, -0.5)
        kps = synthetic_keypoints(det, s2t, rng)
        frames.append(Detections(det, np.full(len(det), 0.9), feats.astype(np.float32), kps))
    return np.array(gt_rows, dtype=np.float64), frames


def run_tracker(tracker, frames: list[Detections], dt: float = 0.1) -> np.ndarray:
    """MOTChallenge result rows ``(k, 10)`` of ``tracker`` over ``frames``."""
    rows = []
    for f, dets in enumerate(frames, start=1):
        out = tracker.step(dets, dt)
        rows += [[f, i, *b, 1, -1, -1, -1] for i, b in zip(out.track_ids, out.boxes, strict=True)]
    return np.array(rows, dtype=np.float64).reshape(-1, 10)
