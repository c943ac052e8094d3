"""A DeepSORT-style tracker (Wojke et al., 2017): Kalman gating + appearance + IoU fallback.

Per frame:

1. every track is predicted (the constant-velocity model of :mod:`trackers.rbpf_model`);
2. **matching cascade**: confirmed tracks, youngest miss first (tracks missed for 1 frame,
   then 2, …), are matched to the remaining detections by the Hungarian algorithm on the
   appearance cost — the smallest cosine distance ``1 - f·η`` between the detection and the
   track's last ``budget`` features — with pairs beyond the Mahalanobis gate (chi-square
   95 % for 4 degrees of freedom) or above ``max_cosine`` excluded;
3. **IoU fallback**: tentative tracks and confirmed tracks missed for exactly one frame are
   matched to the rest on ``1 - IoU`` (IoU at least ``1 - max_iou_distance``);
4. matched tracks are updated, each unmatched detection starts a tentative track, tentative
   tracks die on their first miss and are confirmed after ``n_init`` hits, confirmed tracks
   die after ``max_age`` missed frames.

Frames without features use the IoU stage for every track.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

from trackers.base import Tracker
from trackers.gallery import GallerySpec, empty_arrays, gallery_add, min_bin_distance
from trackers.geometry import cxcywh_to_ltwh, iou_matrix, ltwh_to_cxcywh
from trackers.kalman import CV_H, kf_project, kf_update
from trackers.rbpf_model import MotionModel
from trackers.registry import register_tracker
from trackers.types import Detections, GallerySnapshot, TrackFrame

CHI2_95_4DOF = 9.4877
"""95 % quantile of the chi-square distribution with 4 degrees of freedom."""


def min_cost_matching(cost: np.ndarray, max_cost: float) -> np.ndarray:
    """Hungarian matching keeping pairs with ``cost <= max_cost``.

    Parameters
    ----------
    cost : ndarray, shape (n, m)
        May hold ``inf`` for forbidden pairs.
    max_cost : float

    Returns
    -------
    ndarray, shape (k, 2), int64
        ``(row, column)`` pairs.
    """
    if cost.size == 0:
        return np.zeros((0, 2), np.int64)
    capped = np.where(cost > max_cost, max_cost + 1e-5, cost)
    rows, cols = linear_sum_assignment(capped)
    keep = cost[rows, cols] <= max_cost
    return np.stack([rows[keep], cols[keep]], axis=1).astype(np.int64)


@register_tracker("appearance")
class AppearanceTracker(Tracker):
    """DeepSORT-style tracker with a per-track appearance budget.

    Parameters
    ----------
    max_cosine : float
        Largest cosine distance of an appearance match (DeepSORT: 0.2).
    max_iou_distance : float
        Largest ``1 - IoU`` of an IoU-stage match (DeepSORT: 0.7).
    gate : float
        Squared Mahalanobis gate (default chi-square 95 %, 4 dof).
    budget : int
        Features kept per track (DeepSORT: 100).
    n_init : int
        Hits before a track is confirmed (DeepSORT: 3).
    max_age : int
        Missed frames before a confirmed track dies (DeepSORT: 30 in the MOT setup).
    report_coasting : int
        Also report confirmed tracks missed for at most this many frames.
    min_score : float, optional
        Ignore detections scoring below this.
    meas_pos, meas_size, accel, size_walk, init_vel : float
        Motion model (:class:`trackers.rbpf_model.MotionModel`), in box heights.
    rng : numpy.random.Generator, optional
        Unused (the tracker is deterministic).
    """

    def __init__(
        self,
        max_cosine: float = 0.2,
        max_iou_distance: float = 0.7,
        gate: float = CHI2_95_4DOF,
        budget: int = 100,
        n_init: int = 3,
        max_age: int = 30,
        report_coasting: int = 0,
        min_score: float | None = None,
        meas_pos: float = 0.05,
        meas_size: float = 0.08,
        accel: float = 2.0,
        size_walk: float = 0.1,
        init_vel: float = 0.5,
        rng: np.random.Generator | None = None,
    ) -> None:
        super().__init__(rng)
        if n_init < 1 or max_age < 0 or budget < 1:
            raise ValueError("need n_init >= 1, max_age >= 0 and budget >= 1")
        self.max_cosine, self.max_iou_distance = float(max_cosine), float(max_iou_distance)
        self.gate, self.n_init, self.max_age = float(gate), int(n_init), int(max_age)
        self.report_coasting, self.min_score = int(report_coasting), min_score
        self.spec = GallerySpec(kind="full", budget=budget)
        self.motion = MotionModel(meas_pos, meas_size, accel, size_walk, init_vel)
        self.reset()

    def reset(self) -> None:
        """Forget all tracks; ids restart at 1."""
        self.frame = 0
        self._next_id = 1
        self._x, self._P = np.zeros((0, 6)), np.zeros((0, 6, 6))
        self._ids = np.zeros(0, np.int64)
        self._hits = np.zeros(0, np.int64)
        self._since = np.zeros(0, np.int64)
        self._last = np.zeros(0, np.int64)
        self._gal: tuple[np.ndarray, ...] | None = None

    def _keep(self, mask: np.ndarray) -> None:
        self._x, self._P, self._ids = self._x[mask], self._P[mask], self._ids[mask]
        self._hits, self._since, self._last = self._hits[mask], self._since[mask], self._last[mask]
        if self._gal is not None:
            self._gal = tuple(a[mask] for a in self._gal)

    def _confirmed(self) -> np.ndarray:
        return self._hits >= self.n_init

    # ------------------------------------------------------------------ step
    def step(self, detections: Detections, dt: float) -> TrackFrame:
        """Advance one frame of ``dt`` seconds."""
        if not dt > 0:
            raise ValueError(f"dt must be > 0 seconds, got {dt}")
        self.frame += 1
        rows = np.arange(len(detections))
        if self.min_score is not None:
            rows = rows[detections.scores >= self.min_score]
            detections = detections.subset(rows)
        z = ltwh_to_cxcywh(detections.boxes)
        feats = detections.features
        if feats is not None:
            self._ensure_gallery(feats.shape[1])
        self._x, self._P = self.motion.predict(self._x, self._P, dt)
        self._since += 1
        pairs = self._associate(detections, z, feats)
        det_of_track = np.full(len(self._x), -1, np.int64)
        det_of_track[pairs[:, 0]] = pairs[:, 1]
        self._update(pairs, z, feats)
        unmatched = np.setdiff1d(np.arange(len(z)), pairs[:, 1])
        self._birth(z[unmatched], None if feats is None else feats[unmatched])
        det_of_track = np.concatenate([det_of_track, unmatched])
        out = self._report(det_of_track, rows)
        dead = (~self._confirmed() & (self._since > 0)) | (self._since > self.max_age)
        self._keep(~dead)
        return out

    def _ensure_gallery(self, dim: int) -> None:
        if self._gal is None:
            self._gal = empty_arrays((len(self._x),), self.spec, dim)
        elif self._gal[0].shape[-1] != dim:
            raise ValueError(f"feature dimension changed from {self._gal[0].shape[-1]} to {dim}")

    def _associate(self, detections: Detections, z: np.ndarray, feats: np.ndarray | None):
        """``(track, detection)`` pairs ``(k, 2)`` of the cascade and the IoU stage."""
        n_t, n_d = len(self._x), len(z)
        if n_t == 0 or n_d == 0:
            return np.zeros((0, 2), np.int64)
        free_t = np.ones(n_t, bool)
        free_d = np.ones(n_d, bool)
        found = []
        confirmed = self._confirmed()
        if feats is not None and self._gal is not None:
            cost = self._appearance_cost(z, feats)
            for age in np.unique(self._since[confirmed]).tolist():
                t_idx = np.flatnonzero(confirmed & (self._since == age) & free_t)
                d_idx = np.flatnonzero(free_d)
                if len(d_idx) == 0:
                    break
                m = min_cost_matching(cost[np.ix_(t_idx, d_idx)], self.max_cosine)
                found.append(np.stack([t_idx[m[:, 0]], d_idx[m[:, 1]]], axis=1))
                free_t[t_idx[m[:, 0]]] = False
                free_d[d_idx[m[:, 1]]] = False
            iou_ok = free_t & (~confirmed | (self._since == 1))
        else:
            iou_ok = free_t
        t_idx, d_idx = np.flatnonzero(iou_ok), np.flatnonzero(free_d)
        boxes = cxcywh_to_ltwh(self._x[t_idx][:, [0, 2, 4, 5]])
        cost = 1.0 - iou_matrix(boxes, detections.boxes[d_idx])
        m = min_cost_matching(cost, self.max_iou_distance)
        found.append(np.stack([t_idx[m[:, 0]], d_idx[m[:, 1]]], axis=1))
        return np.concatenate(found).astype(np.int64)

    def _appearance_cost(self, z: np.ndarray, feats: np.ndarray) -> np.ndarray:
        """Cosine distance ``(T, N)`` to each track's closest stored feature, ``inf`` outside
        the Mahalanobis gate."""
        R = self.motion.measurement_noise(self._x[:, 5])
        z_pred, S = kf_project(self._x, self._P, CV_H, R)
        diff = z[None, :, :] - z_pred[:, None, :]
        d2 = np.einsum("tni,tij,tnj->tn", diff, np.linalg.inv(S), diff)
        cosine = 0.5 * min_bin_distance(self._gal, feats) ** 2  # unit features: ‖f-η‖²/2
        return np.where(d2 <= self.gate, cosine, np.inf)

    def _update(self, pairs: np.ndarray, z: np.ndarray, feats: np.ndarray | None) -> None:
        t, d = pairs[:, 0], pairs[:, 1]
        if len(t) == 0:
            return
        R = self.motion.measurement_noise(self._x[t, 5])
        self._x[t], self._P[t] = kf_update(self._x[t], self._P[t], z[d], CV_H, R)
        self._x[t, 4:6] = np.maximum(self._x[t, 4:6], 1.0)
        self._hits[t] += 1
        self._since[t] = 0
        self._last[t] = self.frame
        if feats is not None and self._gal is not None:
            gallery_add(self._gal, (t,), feats[d], np.zeros(len(t), np.int64), self.spec)

    def _birth(self, z: np.ndarray, feats: np.ndarray | None) -> None:
        n = len(z)
        x, P = self.motion.initiate(z)
        self._x, self._P = np.concatenate([self._x, x]), np.concatenate([self._P, P])
        self._ids = np.concatenate([self._ids, self._next_id + np.arange(n)])
        self._next_id += n
        self._hits = np.concatenate([self._hits, np.ones(n, np.int64)])
        self._since = np.concatenate([self._since, np.zeros(n, np.int64)])
        self._last = np.concatenate([self._last, np.full(n, self.frame, np.int64)])
        if self._gal is not None:
            dim = self._gal[0].shape[-1]
            new = empty_arrays((n,), self.spec, dim)
            if feats is not None:
                gallery_add(new, (np.arange(n),), feats, np.zeros(n, np.int64), self.spec)
            self._gal = tuple(np.concatenate([a, b]) for a, b in zip(self._gal, new, strict=True))

    def _report(self, det_of_track: np.ndarray, rows: np.ndarray) -> TrackFrame:
        show = self._confirmed() & (self._since <= self.report_coasting)
        det = det_of_track[show]
        det_rows = rows[np.maximum(det, 0)] if len(rows) else np.zeros(len(det), np.int64)
        boxes = cxcywh_to_ltwh(self._x[show][:, [0, 2, 4, 5]])
        return TrackFrame(self._ids[show], boxes, np.where(det >= 0, det_rows, -1))

    def gallery(self) -> GallerySnapshot:
        """The stored features (``full`` gallery) of the confirmed tracks."""
        keep = self._confirmed()
        if self._gal is None:
            return GallerySnapshot.empty(self.spec.slots, 0, "full")
        return GallerySnapshot(
            track_ids=self._ids[keep],
            bins=self._gal[0][keep].copy(),
            counts=self._gal[1][keep].copy(),
            last_boxes=cxcywh_to_ltwh(self._x[keep][:, [0, 2, 4, 5]]),
            last_frames=self._last[keep].copy(),
            kind="full",
            mean=self._gal[2][keep].copy(),
            n_mean=self._gal[3][keep].copy(),
        )

    def gallery_spec(self) -> GallerySpec:
        """The representation of :meth:`gallery`: a ``full`` ring buffer of ``budget``."""
        return self.spec
