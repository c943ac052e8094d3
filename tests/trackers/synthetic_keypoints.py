"""Keypoints with a chosen S2T ratio inside detection boxes (test helper)."""

from __future__ import annotations

import numpy as np


def synthetic_keypoints(
    boxes: np.ndarray, s2t: np.ndarray, rng: np.random.Generator, jitter: float = 0.01
) -> np.ndarray:
    """Keypoints ``(n, 4, 3)`` inside ltwh ``boxes (n, 4)`` whose S2T ratio is about ``s2t``.

    Shoulders sit at 20 % and hips at 50 % of the box height; the torso length is 30 % of the
    height and the signed shoulder/hip x-offset is ``s2t`` times it. Pixel jitter has standard
    deviation ``jitter`` box heights; confidences are uniform in [0.5, 1]. Rows with NaN
    ``s2t`` get zero confidences (undefined orientation).
    """
    n = len(boxes)
    left, top, w, h = boxes.T
    cx = left + w / 2
    half = np.nan_to_num(s2t) * 0.3 * h / 2
    kp = np.zeros((n, 4, 3))
    kp[:, 0, 0], kp[:, 1, 0] = cx + half, cx - half  # right / left shoulder
    kp[:, 2, 0], kp[:, 3, 0] = cx + half, cx - half  # right / left hip
    kp[:, :2, 1] = (top + 0.2 * h)[:, None]
    kp[:, 2:, 1] = (top + 0.5 * h)[:, None]
    kp[:, :, :2] += rng.normal(0.0, 1.0, (n, 4, 2)) * (jitter * h)[:, None, None]
    kp[:, :, 2] = rng.uniform(0.5, 1.0, (n, 4))
    kp[np.isnan(s2t), :, 2] = 0.0
    return kp
