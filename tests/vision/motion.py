"""Walking direction relative to the camera from MOTChallenge ground truth (test helper).

TUD-Stadtmitte's ground truth gives each box a ground-plane position. A homography fitted
(DLT, least squares) from those positions to the boxes' foot points maps the ground to the
image; at a person's position, the ground direction "towards the camera" is the one whose
image moves straight down (toward the bottom of the image, where the ground is nearest).
The cosine between a person's ground velocity (a line fitted to ±``window`` frames of
positions) and that direction is +1 for walking straight at the camera (front view, S2T < 0)
and -1 for walking straight away (back view, S2T > 0).
"""

from __future__ import annotations

import numpy as np


def fit_homography(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """3 x 3 ``H`` with ``dst ~ H src`` (least squares over all points)."""
    x, y = src[:, 0], src[:, 1]
    u, v = dst[:, 0], dst[:, 1]
    a = np.zeros((2 * len(src), 9))
    a[0::2, 0], a[0::2, 1], a[0::2, 2] = x, y, 1
    a[0::2, 6], a[0::2, 7], a[0::2, 8] = -u * x, -u * y, -u
    a[1::2, 3], a[1::2, 4], a[1::2, 5] = x, y, 1
    a[1::2, 6], a[1::2, 7], a[1::2, 8] = -v * x, -v * y, -v
    return np.linalg.svd(a)[2][-1].reshape(3, 3)


def apply_homography(h: np.ndarray, p: np.ndarray) -> np.ndarray:
    q = np.column_stack([p, np.ones(len(p))]) @ h.T
    return q[:, :2] / q[:, 2:]


def ground_velocity(frame: np.ndarray, ids: np.ndarray, xy: np.ndarray, window: int) -> np.ndarray:
    """Velocity ``(n, 2)`` per frame of each row (NaN with fewer than 5 samples in window)."""
    vel = np.full((len(frame), 2), np.nan)
    for pid in np.unique(ids):
        idx = np.flatnonzero(ids == pid)
        idx = idx[np.argsort(frame[idx])]
        f = frame[idx]
        for j, row in enumerate(idx):
            near = np.abs(f - f[j]) <= window
            if near.sum() < 5:
                continue
            a = np.column_stack([f[near] - f[j], np.ones(near.sum())])
            vel[row] = np.linalg.lstsq(a, xy[idx][near], rcond=None)[0][0]
    return vel


def toward_camera_cosine(
    frame: np.ndarray,
    ids: np.ndarray,
    boxes: np.ndarray,
    xy: np.ndarray,
    fps: float,
    window: int = 5,
    min_speed: float = 0.3,
) -> np.ndarray:
    """Cosine ``(n,)`` between walking and towards-the-camera (NaN when slower than
    ``min_speed`` m/s or too short a track)."""
    feet = np.column_stack([boxes[:, 0] + boxes[:, 2] / 2, boxes[:, 1] + boxes[:, 3]])
    h = fit_homography(xy, feet)
    vel = ground_velocity(frame, ids, xy, window)
    eps = 1e-3
    base = apply_homography(h, xy)
    jac = np.stack(
        [
            (apply_homography(h, xy + np.array([eps, 0.0])) - base) / eps,
            (apply_homography(h, xy + np.array([0.0, eps])) - base) / eps,
        ],
        axis=2,
    )
    toward = np.linalg.solve(jac, np.tile([0.0, 1.0], (len(jac), 1))[:, :, None])[:, :, 0]
    cos = (vel * toward).sum(1) / np.linalg.norm(vel, axis=1) / np.linalg.norm(toward, axis=1)
    cos[np.linalg.norm(vel, axis=1) * fps < min_speed] = np.nan
    return cos
