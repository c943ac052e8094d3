"""Intersection over union of axis-aligned boxes given as ``left, top, width, height``.

The arithmetic follows TrackEval's ``_calculate_box_ious`` step by step (corners first, areas
from corners, degenerate boxes and unions at most machine epsilon give IoU 0), so thresholds
at exactly 0.5 fall the same way as in TrackEval.
"""

from __future__ import annotations

import numpy as np

EPS = float(np.finfo(np.float64).eps)
"""Machine epsilon of float64, the tolerance TrackEval uses in its comparisons."""


def _corners(boxes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``x0, y0, x1, y1`` of ``(..., 4)`` boxes in ``left, top, width, height``."""
    x0, y0 = boxes[..., 0], boxes[..., 1]
    return x0, y0, x0 + boxes[..., 2], y0 + boxes[..., 3]


def iou_pairs(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """IoU of row-aligned box pairs.

    Parameters
    ----------
    a, b : ndarray, shape (n, 4), float64
        Boxes ``left, top, width, height`` in pixels; row i of ``a`` is compared with row i
        of ``b``.

    Returns
    -------
    ndarray, shape (n,), float64
        IoU in [0, 1].
    """
    ax0, ay0, ax1, ay1 = _corners(np.asarray(a, dtype=np.float64))
    bx0, by0, bx1, by1 = _corners(np.asarray(b, dtype=np.float64))
    inter = np.maximum(np.minimum(ax1, bx1) - np.maximum(ax0, bx0), 0) * np.maximum(
        np.minimum(ay1, by1) - np.maximum(ay0, by0), 0
    )
    area_a = (ax1 - ax0) * (ay1 - ay0)
    area_b = (bx1 - bx0) * (by1 - by0)
    union = area_a + area_b - inter
    degenerate = (area_a <= EPS) | (area_b <= EPS) | (union <= EPS)
    inter = np.where(degenerate, 0.0, inter)
    union = np.where(union <= EPS, 1.0, union)
    return inter / union


def iou_matrix(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """IoU of every box in ``a`` with every box in ``b``.

    Parameters
    ----------
    a : ndarray, shape (n, 4), float64
    b : ndarray, shape (m, 4), float64
        Boxes ``left, top, width, height`` in pixels.

    Returns
    -------
    ndarray, shape (n, m), float64
    """
    a = np.asarray(a, dtype=np.float64).reshape(-1, 4)
    b = np.asarray(b, dtype=np.float64).reshape(-1, 4)
    n, m = len(a), len(b)
    out = iou_pairs(np.repeat(a, m, axis=0), np.tile(b, (n, 1)))
    return out.reshape(n, m)
