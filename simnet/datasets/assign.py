"""The identity behind each replayed detection, by IoU matching to ground truth."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

from simnet.datasets.tables import BoxTable
from trackers.geometry import iou_matrix

_INFEASIBLE = 1e6


def match_to_truth(
    det_boxes: np.ndarray, gt_boxes: np.ndarray, threshold: float = 0.5
) -> np.ndarray:
    """Match detections to ground truth one-to-one at IoU >= ``threshold``.

    The matching is the assignment that first maximises the number of pairs with
    IoU >= ``threshold`` and then their total IoU (Hungarian algorithm), as in the
    CLEAR-MOT evaluation.

    Parameters
    ----------
    det_boxes : ndarray, shape (n, 4)
        Detections, ltwh px.
    gt_boxes : ndarray, shape (m, 4)
        Ground truth of the same frame, ltwh px.
    threshold : float
        Minimum IoU of a match.

    Returns
    -------
    ndarray, shape (n,), int64
        Row of the matched ground truth, -1 for unmatched detections.
    """
    out = np.full(len(det_boxes), -1, np.int64)
    if len(det_boxes) == 0 or len(gt_boxes) == 0:
        return out
    iou = iou_matrix(det_boxes, gt_boxes)
    ok = iou >= threshold
    if not ok.any():
        return out
    cost = np.where(ok, 1.0 - iou, _INFEASIBLE)
    rows, cols = linear_sum_assignment(cost)
    good = ok[rows, cols]
    out[rows[good]] = cols[good]
    return out


def assign_identities(
    det_boxes: np.ndarray, gt_boxes: np.ndarray, gt_ids: np.ndarray, threshold: float = 0.5
) -> np.ndarray:
    """Identity ``(n,)`` int64 behind each detection (:func:`match_to_truth`), -1 = clutter."""
    m = match_to_truth(det_boxes, gt_boxes, threshold)
    ids = np.asarray(gt_ids, dtype=np.int64)
    return np.where(m >= 0, ids[np.maximum(m, 0)] if len(ids) else -1, -1).astype(np.int64)


def assign_table(det: BoxTable, gt: BoxTable, threshold: float = 0.5) -> np.ndarray:
    """:func:`assign_identities` for every frame of a detection table.

    Returns
    -------
    ndarray, shape (len(det),), int64
        Identity behind each detection row (table order), -1 for clutter.
    """
    out = np.full(len(det), -1, np.int64)
    for f in det.frames:
        d, g = det.at(int(f)), gt.at(int(f))
        out[d] = assign_identities(det.boxes[d], gt.boxes[g], gt.ids[g], threshold)
    return out
