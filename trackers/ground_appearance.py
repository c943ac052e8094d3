"""Ground-plane SORT with appearance: positions gate, appearance re-identifies.

The ground SORT of :mod:`trackers.ground_sort` plus a per-track appearance model, an
exponential moving average of the unit re-ID features of its detections (renormalized,
momentum ``ema``). With the cosine distance ``a = 1 - f·η``, a detection–track pair is
allowed when

- the track was matched within ``reid_gap`` s and the position test of ground SORT passes
  (Mahalanobis gate and the likelihood test against a new person) and ``a <=
  max_cosine_gated``: a person followed from frame to frame keeps its track even when one
  frame's feature is poor (single-frame distances of calibrated features reach 0.8), or
- ``a <= max_cosine`` and either the position test passes or the detection is *reachable*:
  its distance from the track's last matched position is at most ``max_speed`` times the
  time since, plus three measurement stds (a re-identification after the camera looked
  away or the person was hidden; the track restarts from the detection, zero velocity).

The assignment minimizes ``Σ min(d² + ln det S, c_new) + app_weight · a`` over the pairs
*and* the detections left to start new tracks, each charged ``c_new + app_weight ·
app_new``: ``c_new`` is the position cost at which a match is no likelier than a new person
(the cost a reachable re-identified pair is charged), ``app_new`` the cosine distance at
which a detection is as likely a new person as the track's. So a re-identification is
taken only when its appearance is closer than ``app_new`` — not merely because it passes
the gates. Frames without features fall back to ground SORT.
"""

from __future__ import annotations

import numpy as np

from trackers.ground_sort import CHI2_99_2DOF, GroundSortTracker, gated_assignment
from trackers.types import Detections


class GroundAppearanceTracker(GroundSortTracker):
    """Ground SORT with an appearance gallery per track (see the module docstring).

    Parameters
    ----------
    max_cosine : float
        Largest cosine distance of a match (of a re-identification).
    max_cosine_gated : float
        Largest cosine distance of a match of a track followed within ``reid_gap`` s that
        passes the position test.
    reid_gap : float
        Tracks unmatched for longer than this (s) need ``max_cosine``.
    app_new : float or None
        Cosine distance at which starting a new track costs as much as a match (with
        ``c_new``); None: every allowed pair is taken (largest assignment).
    app_weight : float
        Weight of the cosine distance in the association cost (cost units per unit
        distance; the position cost is a negative log-likelihood).
    ema : float
        Momentum of the per-track feature average, in [0, 1).
    max_speed : float
        Fastest plausible walking speed for re-identification, m/s.
    max_coast : float
        Longest time a track survives without a match, s (longer than ground SORT's:
        appearance can bring it back).
    **kwargs
        Ground SORT parameters (:class:`trackers.ground_sort.GroundSortTracker`).
    """

    def __init__(
        self,
        max_cosine: float = 0.6,
        max_cosine_gated: float = 1.0,
        reid_gap: float = 1.0,
        app_new: float | None = 0.4,
        app_weight: float = 30.0,
        ema: float = 0.9,
        max_speed: float = 2.5,
        max_coast: float = 60.0,
        max_age: int = 4,
        min_hits: int = 3,
        min_score: float | None = None,
        gate: float = CHI2_99_2DOF,
        accel: float = 0.5,
        init_speed: float = 1.5,
        meas_floor: float = 0.1,
        foot_sigma_u: float = 0.05,
        foot_sigma_v: float = 0.06,
        max_range: float = 60.0,
        foot_offset: float = 0.25,
        new_density: float = 1e-4,
        view_sigma: float = 2.0,
        rng: np.random.Generator | None = None,
    ) -> None:
        if not 0.0 <= ema < 1.0 or max_cosine <= 0 or app_weight < 0 or max_speed <= 0:
            raise ValueError("need 0 <= ema < 1, max_cosine > 0, app_weight >= 0, max_speed > 0")
        self.max_cosine, self.app_weight = float(max_cosine), float(app_weight)
        self.max_cosine_gated, self.reid_gap = float(max_cosine_gated), float(reid_gap)
        self.app_new = None if app_new is None else float(app_new)
        self.ema, self.max_speed = float(ema), float(max_speed)
        super().__init__(
            max_age=max_age,
            min_hits=min_hits,
            min_score=min_score,
            gate=gate,
            accel=accel,
            init_speed=init_speed,
            meas_floor=meas_floor,
            foot_sigma_u=foot_sigma_u,
            foot_sigma_v=foot_sigma_v,
            max_range=max_range,
            foot_offset=foot_offset,
            max_coast=max_coast,
            new_density=new_density,
            view_sigma=view_sigma,
            rng=rng,
        )

    def reset(self) -> None:
        """Forget all tracks and galleries."""
        super().reset()
        self._feat: np.ndarray | None = None
        self._last_xy = np.zeros((0, 2))
        self._frame_feats: np.ndarray | None = None
        self._restart = np.zeros(0, bool)

    def _keep(self, mask: np.ndarray) -> None:
        super()._keep(mask)
        self._last_xy = self._last_xy[mask]
        if self._feat is not None:
            self._feat = self._feat[mask]

    def _match(self, detections: Detections, rows: np.ndarray, z: np.ndarray, R: np.ndarray):  # type: ignore[no-untyped-def]
        feats = None if detections.features is None else detections.features[rows]
        self._frame_feats = feats
        if feats is None or self._feat is None or len(self._x) == 0 or len(z) == 0:
            self._restart = np.zeros(0, bool)
            return super()._match(detections, rows, z, R)
        cost, gated_pos = self._cost(z, R)
        app = 1.0 - feats.astype(np.float64) @ self._feat.T.astype(np.float64)
        app[:, ~self._feat.any(axis=1)] = 0.0  # tracks never seen with a feature: neutral
        gap = self.time - self._last_time
        reach = self.max_speed * gap + 3.0 * np.sqrt(np.trace(R, axis1=1, axis2=2))[:, None]
        dist = np.hypot(
            z[:, None, 0] - self._last_xy[None, :, 0], z[:, None, 1] - self._last_xy[None, :, 1]
        )
        reid = (dist <= reach) & ~gated_pos
        recent = gap <= self.reid_gap
        loose = gated_pos & recent[None, :] & (app <= self.max_cosine_gated)
        gated = loose | ((gated_pos | reid) & (app <= self.max_cosine))
        c_new = self._new_cost()
        pos_cost = np.minimum(cost, c_new)
        total = pos_cost + self.app_weight * app
        u = c_new + self.app_weight * self.app_new if self.app_new is not None else None
        pairs, unmatched, _ = gated_assignment(total, gated, u)
        self._restart = reid[pairs[:, 0], pairs[:, 1]] if len(pairs) else np.zeros(0, bool)
        return pairs, unmatched

    def _update(self, pairs: np.ndarray, z: np.ndarray, R: np.ndarray, boxes: np.ndarray) -> None:
        restart = self._restart if len(self._restart) == len(pairs) else np.zeros(len(pairs), bool)
        keep = pairs[~restart]
        if len(keep):
            super()._update(keep, z, R, boxes)
        for d, t in pairs[restart].tolist():  # re-identified: restart the kinematics
            self._x[t] = 0.0
            self._x[t, :2] = z[d]
            self._P[t] = 0.0
            self._P[t, :2, :2] = R[d]
            self._P[t, 2, 2] = self._P[t, 3, 3] = self.init_speed**2
            self._since_update[t] = 0
            self._hit_streak[t] += 1
            self._boxes[t] = boxes[d]
            self._last_time[t] = self.time
        d, t = pairs[:, 0], pairs[:, 1]
        self._last_xy[t] = z[d]
        feats = self._frame_feats
        if feats is not None and self._feat is not None:
            mixed = self.ema * self._feat[t] + (1.0 - self.ema) * feats[d]
            self._feat[t] = mixed / np.maximum(np.linalg.norm(mixed, axis=1, keepdims=True), 1e-12)

    def _on_born(self, detections: Detections, rows: np.ndarray) -> None:
        n = len(rows)
        if n == 0 and (self._frame_feats is None or self._feat is not None):
            return  # nothing to append (a gallery is still started on the first features)
        self._last_xy = np.concatenate([self._last_xy, self._x[len(self._x) - n :, :2]])
        feats = self._frame_feats
        if feats is None:
            if self._feat is not None:
                self._feat = np.concatenate([self._feat, np.zeros((n, self._feat.shape[1]))])
            return
        new = detections.features[rows] if detections.features is not None else None
        assert new is not None
        if self._feat is None:
            self._feat = np.zeros((len(self._x) - n, new.shape[1]), np.float32)
        self._feat = np.concatenate([self._feat, new.astype(np.float32)])
