"""Box geometry shared by the trackers: conversions and the pairwise IoU matrix.

Boxes are ``(left, top, width, height)`` ("ltwh") in pixels unless a function says
otherwise; ``xyxy`` is ``(x1, y1, x2, y2)`` and ``cxcywh`` is ``(cx, cy, w, h)``.
All functions are vectorized over leading axes.
"""

from __future__ import annotations

import numpy as np


def ltwh_to_xyxy(boxes: np.ndarray) -> np.ndarray:
    """Convert ``(..., 4)`` ltwh boxes to ``(..., 4)`` xyxy corners."""
    b = np.asarray(boxes, dtype=np.float64)
    return np.concatenate([b[..., :2], b[..., :2] + b[..., 2:4]], axis=-1)


def xyxy_to_ltwh(boxes: np.ndarray) -> np.ndarray:
    """Convert ``(..., 4)`` xyxy corners to ``(..., 4)`` ltwh boxes."""
    b = np.asarray(boxes, dtype=np.float64)
    return np.concatenate([b[..., :2], b[..., 2:4] - b[..., :2]], axis=-1)


def ltwh_to_cxcywh(boxes: np.ndarray) -> np.ndarray:
    """Convert ``(..., 4)`` ltwh boxes to ``(..., 4)`` centre-size boxes."""
    b = np.asarray(boxes, dtype=np.float64)
    return np.concatenate([b[..., :2] + 0.5 * b[..., 2:4], b[..., 2:4]], axis=-1)


def cxcywh_to_ltwh(boxes: np.ndarray) -> np.ndarray:
    """Convert ``(..., 4)`` centre-size boxes to ``(..., 4)`` ltwh boxes."""
    b = np.asarray(boxes, dtype=np.float64)
    return np.concatenate([b[..., :2] - 0.5 * b[..., 2:4], b[..., 2:4]], axis=-1)


def iou_matrix(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Pairwise intersection over union of two sets of ltwh boxes.

    Parameters
    ----------
    a : ndarray, shape (n, 4)
        ltwh boxes in pixels.
    b : ndarray, shape (m, 4)
        ltwh boxes in pixels.

    Returns
    -------
    ndarray, shape (n, m), float64
        ``IoU[i, j]`` in ``[0, 1]``; 0 where the union is empty (degenerate boxes).
        Areas are ``w * h`` (continuous coordinates, no "+1" pixel convention), as in SORT
        and py-motmetrics.
    """
    a = np.asarray(a, dtype=np.float64).reshape(-1, 4)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 4)
    ax1, ay1 = a[:, 0:1], a[:, 1:2]
    ax2, ay2 = ax1 + a[:, 2:3], ay1 + a[:, 3:4]
    bx1, by1 = b[None, :, 0], b[None, :, 1]
    bx2, by2 = bx1 + b[None, :, 2], by1 + b[None, :, 3]
    iw = np.clip(np.minimum(ax2, bx2) - np.maximum(ax1, bx1), 0.0, None)
    ih = np.clip(np.minimum(ay2, by2) - np.maximum(ay1, by1), 0.0, None)
    inter = iw * ih
    union = (a[:, 2:3] * a[:, 3:4]) + (b[None, :, 2] * b[None, :, 3]) - inter
    out = np.zeros_like(inter)
    np.divide(inter, union, out=out, where=union > 0)
    return out
