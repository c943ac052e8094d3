"""Who covers whom: the occluder of each detection, and the keypoints a nearer person hides.

The camera model already computes each person's visible fraction from depth-ordered box
overlap (:mod:`simnet.sensing.occlusion`). Occlusion mixing in the appearance model
(``AppearanceModel(occlusion_mix=…)``) also needs *whose* look covers a box, and a pose
estimator finds no shoulder or hip that another person stands in front of. Both follow from
the same boxes and depths:

- the **main occluder** of a box is the nearer overlapping box with the largest
  intersection (none when no nearer box overlaps);
- a keypoint is **hidden** when it lies inside the box of a nearer person; its confidence
  becomes 0 (and its coordinates 0), as for a keypoint BlazePose does not find.
"""

from __future__ import annotations

import numpy as np


def main_occluder(boxes: np.ndarray, depth: np.ndarray) -> np.ndarray:
    """Index ``(n,)`` of the nearer box covering most of each box (-1: none).

    Parameters
    ----------
    boxes : ndarray, shape (n, 4)
        ``left, top, width, height`` px.
    depth : ndarray, shape (n,)
        Distance from the camera or any monotone proxy (smaller = nearer).
    """
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    d = np.asarray(depth, dtype=np.float64).reshape(-1)
    if len(b) == 0:
        return np.zeros(0, np.int64)
    x1, y1, x2, y2 = b[:, 0], b[:, 1], b[:, 0] + b[:, 2], b[:, 1] + b[:, 3]
    w = np.minimum(x2[:, None], x2[None, :]) - np.maximum(x1[:, None], x1[None, :])
    h = np.minimum(y2[:, None], y2[None, :]) - np.maximum(y1[:, None], y1[None, :])
    inter = np.clip(w, 0.0, None) * np.clip(h, 0.0, None)
    inter = np.where(d[None, :] < d[:, None], inter, 0.0)
    best = np.argmax(inter, axis=1)
    return np.where(inter[np.arange(len(b)), best] > 0, best, -1).astype(np.int64)


def detection_cover(
    source: np.ndarray,
    visibility: np.ndarray,
    boxes: np.ndarray,
    depth: np.ndarray,
    person_ids: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Covered fraction and occluder identity of each detection.

    Parameters
    ----------
    source : ndarray, shape (k,), int
        Index of each detection's person among the ``n`` people in view (-1: clutter).
    visibility : ndarray, shape (n,)
        Visible fraction of each person in view.
    boxes, depth : ndarray, shapes (n, 4), (n,)
        Their boxes and depths.
    person_ids : ndarray, shape (n,), int
        Their identities.

    Returns
    -------
    covered : ndarray, shape (k,)
        ``1 - visibility`` of the detected person (0 for clutter).
    occluder : ndarray, shape (k,), int64
        Identity of its main occluder (-1: none, or clutter).
    """
    src = np.asarray(source, dtype=np.int64).reshape(-1)
    true = src >= 0
    covered = np.zeros(len(src))
    occluder = np.full(len(src), -1, np.int64)
    if not true.any():
        return covered, occluder
    vis = np.nan_to_num(np.asarray(visibility, dtype=np.float64), nan=1.0)
    covered[true] = 1.0 - np.clip(vis[src[true]], 0.0, 1.0)
    occ = main_occluder(boxes, depth)[src[true]]
    ids = np.asarray(person_ids, dtype=np.int64)
    occluder[true] = np.where(occ >= 0, ids[np.maximum(occ, 0)], -1)
    return covered, occluder


def hide_covered_keypoints(
    keypoints: np.ndarray, source: np.ndarray, boxes: np.ndarray, depth: np.ndarray
) -> np.ndarray:
    """Keypoints ``(k, 4, 3)`` with those inside a nearer person's box set to missing.

    Parameters
    ----------
    keypoints : ndarray, shape (k, 4, 3)
        (Rs, Ls, Rh, Lh) x (x px, y px, confidence) of each detection.
    source : ndarray, shape (k,), int
        Index of each detection's person among the people in view (-1: clutter, unchanged).
    boxes, depth : ndarray, shapes (n, 4), (n,)
        Boxes and depths of the people in view.
    """
    out = np.array(keypoints, dtype=np.float64, copy=True)
    src = np.asarray(source, dtype=np.int64).reshape(-1)
    true = np.flatnonzero(src >= 0)
    if len(true) == 0 or len(boxes) < 2:
        return out
    b = np.asarray(boxes, dtype=np.float64)
    d = np.asarray(depth, dtype=np.float64)
    x, y = out[true, :, 0][:, :, None], out[true, :, 1][:, :, None]  # (t, 4, 1)
    inside = (x >= b[:, 0]) & (x <= b[:, 0] + b[:, 2]) & (y >= b[:, 1]) & (y <= b[:, 1] + b[:, 3])
    nearer = d[None, :] < d[src[true]][:, None]  # (t, n)
    hidden = (inside & nearer[:, None, :]).any(axis=2) & (out[true, :, 2] > 0)
    rows, parts = np.nonzero(hidden)
    out[true[rows], parts] = 0.0
    return out
