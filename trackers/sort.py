"""SORT (Bewley et al., 2016, "Simple Online and Realtime Tracking"), faithful and batched.

This reproduces the reference implementation's behaviour on every frame:

- one Kalman filter per track on ``[u, v, s, r, u̇, v̇, ṡ]`` (box centre, area, aspect ratio
  w/h, and the rates of the first three), unit-frame constant velocity, with the reference's
  noise settings: ``R = diag(1, 1, 10, 10)``, ``P₀ = 10·diag(1, 1, 1, 1, 1000, 1000, 1000)``,
  ``Q = diag(1, 1, 1, 1, 0.01, 0.01, 0.0001)``; the area rate is zeroed before a prediction
  that would make the area non-positive, and a track whose predicted box is not finite is
  dropped;
- association by IoU between detections and predicted boxes: when every detection and track
  has at most one candidate above the threshold those pairs are taken directly, otherwise the
  Hungarian algorithm maximizes total IoU; pairs below ``iou_threshold`` are rejected;
- a new track per unmatched detection; tracks unmatched for more than ``max_age`` frames die;
- a track is reported when it was matched this frame and has a hit streak of at least
  ``min_hits`` (or while the tracker's frame count is at most ``min_hits``), with its
  Kalman-state box and a 1-based id.

The filters of all tracks are stacked and predicted/updated in single numpy calls. Time is
counted in frames: ``dt`` passed to :meth:`SortTracker.step` is ignored, as in the original.

On a moving camera, ``motion_compensation=True`` warps every predicted box by the camera's
own motion between the two frames (known from the estimated poses the runner passes with
:meth:`SortTracker.set_view`): the box's foot point follows the ground-plane homography and
its size the ratio of depths (:func:`trackers.ground_projection.warp_boxes`). Off by default
(the reference behaviour).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

from trackers.base import Tracker
from trackers.geometry import iou_matrix
from trackers.ground_camera import ViewAware
from trackers.ground_projection import warp_boxes
from trackers.kalman import kf_predict, kf_update
from trackers.registry import register_tracker
from trackers.types import Detections, TrackFrame

_F = np.eye(7)
_F[0, 4] = _F[1, 5] = _F[2, 6] = 1.0
_H = np.eye(4, 7)
_R = np.diag([1.0, 1.0, 10.0, 10.0])
_P0 = np.diag([10.0, 10.0, 10.0, 10.0, 1e4, 1e4, 1e4])
_Q = np.diag([1.0, 1.0, 1.0, 1.0, 1e-2, 1e-2, 1e-4])
_NO_TRACKS = TrackFrame.empty()  # shared: zero-length arrays hold nothing to change


def ltwh_to_z(boxes: np.ndarray) -> np.ndarray:
    """ltwh boxes ``(n, 4)`` to SORT measurements ``(n, 4)``: centre u, v, area s, aspect r."""
    w, h = boxes[:, 2], boxes[:, 3]
    return np.stack([boxes[:, 0] + w / 2, boxes[:, 1] + h / 2, w * h, w / h], axis=1)


def z_to_ltwh(x: np.ndarray) -> np.ndarray:
    """SORT states ``(n, ≥4)`` to ltwh boxes ``(n, 4)``; NaN where ``s·r < 0``."""
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.sqrt(x[:, 2] * x[:, 3])
        h = x[:, 2] / w
    return np.stack([x[:, 0] - w / 2, x[:, 1] - h / 2, w, h], axis=1)


def associate(iou: np.ndarray, iou_threshold: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """SORT's detection-to-track assignment on an IoU matrix.

    Parameters
    ----------
    iou : ndarray, shape (n_det, n_trk)
    iou_threshold : float
        Minimum IoU of an accepted pair.

    Returns
    -------
    matches : ndarray, shape (k, 2), int64
        ``(detection, track)`` pairs.
    unmatched_dets : ndarray, shape (n_det - k,), int64
    unmatched_trks : ndarray, shape (n_trk - k,), int64
    """
    n_det, n_trk = iou.shape
    if min(n_det, n_trk) == 0:
        pairs = np.zeros((0, 2), np.int64)
    else:
        above = iou > iou_threshold
        if above.sum(1).max() == 1 and above.sum(0).max() == 1:
            pairs = np.argwhere(above)
        else:
            rows, cols = linear_sum_assignment(-iou)
            pairs = np.stack([rows, cols], axis=1)
    pairs = pairs[iou[pairs[:, 0], pairs[:, 1]] >= iou_threshold]
    free_det = np.ones(n_det, bool)
    free_det[pairs[:, 0]] = False
    free_trk = np.ones(n_trk, bool)
    free_trk[pairs[:, 1]] = False
    unmatched_dets = np.flatnonzero(free_det).astype(np.int64)
    unmatched_trks = np.flatnonzero(free_trk).astype(np.int64)
    return pairs.astype(np.int64), unmatched_dets, unmatched_trks


@register_tracker("sort")
class SortTracker(ViewAware, Tracker):
    """Simple Online and Realtime Tracking (Bewley et al., 2016).

    Parameters
    ----------
    max_age : int
        Frames a track may go unmatched before it is deleted (reference default 1).
    min_hits : int
        Consecutive matches before a track is reported (reference default 3).
    iou_threshold : float
        Minimum IoU for a detection-track match (reference default 0.3).
    min_score : float or None
        Detections scoring below this are ignored; ``None`` (the reference behaviour)
        keeps all of them.
    motion_compensation : bool
        Warp predicted boxes by the camera's motion between frames (needs
        :meth:`set_view` before each step; without two views nothing is warped).
    rng : numpy.random.Generator, optional
        Unused (SORT is deterministic).
    """

    def __init__(
        self,
        max_age: int = 1,
        min_hits: int = 3,
        iou_threshold: float = 0.3,
        min_score: float | None = None,
        motion_compensation: bool = False,
        rng: np.random.Generator | None = None,
    ) -> None:
        super().__init__(rng)
        self.motion_compensation = bool(motion_compensation)
        if max_age < 0 or min_hits < 0:
            raise ValueError(f"max_age and min_hits must be >= 0, got {max_age}, {min_hits}")
        if not 0.0 <= iou_threshold <= 1.0:
            raise ValueError(f"iou_threshold must be in [0, 1], got {iou_threshold}")
        self.max_age = int(max_age)
        self.min_hits = int(min_hits)
        self.iou_threshold = float(iou_threshold)
        self.min_score = min_score
        self.reset()

    @property
    def needs_view(self) -> bool:
        """Camera views are used only for motion compensation."""
        return self.motion_compensation

    def reset(self) -> None:
        """Forget all tracks and restart ids at 1 and the frame count at 0."""
        self.frame_count = 0
        self._next_id = 1
        self._x = np.zeros((0, 7))
        self._P = np.zeros((0, 7, 7))
        self._ids = np.zeros(0, np.int64)
        self._hit_streak = np.zeros(0, np.int64)
        self._since_update = np.zeros(0, np.int64)
        self.clear_views()

    def _keep(self, mask: np.ndarray) -> None:
        self._x, self._P, self._ids = self._x[mask], self._P[mask], self._ids[mask]
        self._hit_streak = self._hit_streak[mask]
        self._since_update = self._since_update[mask]

    def _predict(self) -> np.ndarray:
        """Predict every track one frame; drop non-finite ones; return predicted ltwh boxes."""
        self._x[self._x[:, 6] + self._x[:, 2] <= 0, 6] = 0.0
        self._x, self._P = kf_predict(self._x, self._P, _F, _Q)
        self._hit_streak[self._since_update > 0] = 0
        self._since_update += 1
        if self.motion_compensation and self.prev_view is not None and self.view is not None:
            self._compensate()
        boxes = z_to_ltwh(self._x)
        finite = np.isfinite(boxes).all(axis=1)
        if not finite.all():
            self._keep(finite)
            boxes = boxes[finite]
        return boxes

    def _compensate(self) -> None:
        """Carry the predicted boxes through the camera's motion since the last frame."""
        assert self.prev_view is not None and self.view is not None
        boxes = z_to_ltwh(self._x)
        finite = np.isfinite(boxes).all(axis=1)
        warped = warp_boxes(boxes[finite], self.prev_view, self.view)
        self._x[finite, :4] = ltwh_to_z(warped)

    def _birth(self, z: np.ndarray) -> None:
        n = len(z)
        x = np.zeros((n, 7))
        x[:, :4] = z
        self._x = np.concatenate([self._x, x])
        self._P = np.concatenate([self._P, np.broadcast_to(_P0, (n, 7, 7))])
        self._ids = np.concatenate([self._ids, np.arange(self._next_id, self._next_id + n)])
        self._next_id += n
        self._hit_streak = np.concatenate([self._hit_streak, np.zeros(n, np.int64)])
        self._since_update = np.concatenate([self._since_update, np.zeros(n, np.int64)])

    def step(self, detections: Detections, dt: float = 1.0) -> TrackFrame:
        """Process one frame of detections; ``dt`` is ignored (SORT counts frames)."""
        self.frame_count += 1
        if len(detections) == 0 and len(self._x) == 0:
            return _NO_TRACKS  # nothing to predict, match or birth (empty views)
        rows = np.arange(len(detections))
        if self.min_score is not None:
            rows = rows[detections.scores >= self.min_score]
        det_boxes = detections.boxes[rows]
        trk_boxes = self._predict()
        matches, unmatched, _ = associate(iou_matrix(det_boxes, trk_boxes), self.iou_threshold)
        z = ltwh_to_z(det_boxes)
        n_old = len(self._x)
        det_of_track = np.full(n_old, -1, np.int64)
        if len(matches):
            d, t = matches[:, 0], matches[:, 1]
            self._x[t], self._P[t] = kf_update(self._x[t], self._P[t], z[d], _H, _R)
            self._since_update[t] = 0
            self._hit_streak[t] += 1
            det_of_track[t] = rows[d]
        self._birth(z[unmatched])
        det_of_track = np.concatenate([det_of_track, rows[unmatched]])
        shown = (self._since_update < 1) & (
            (self._hit_streak >= self.min_hits) | (self.frame_count <= self.min_hits)
        )
        out = TrackFrame(self._ids[shown], z_to_ltwh(self._x[shown]), det_of_track[shown])
        self._keep(self._since_update <= self.max_age)
        return out
