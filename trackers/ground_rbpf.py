"""The RBPF on the ground plane: a measurement-space adapter around :mod:`trackers.rbpf`.

The particle filter itself is unchanged. Each frame the adapter back-projects the
detections' foot points (:func:`trackers.ground_projection.back_project`) and hands the
filter *pseudo-boxes* in a metric image: a box of constant size ``pseudo_height`` m (width
0.41 of it) centred at the ground position, at ``SCALE`` pseudo-pixels per metre, with the
detections' scores, features and keypoints unchanged (so orientation bins and appearance
work as before). The filter's motion model, whose noises are multiples of the box height,
then runs in metres: the adapter sets them from metric parameters
(``meas_pos = ground_sigma / pseudo_height``, ``accel = ground_accel / pseudo_height``,
``init_vel = ground_init_vel / pseudo_height``). Presets keep their meaning
(``pos-ori`` etc. choose position/appearance terms and the gallery as in the image).

The filter's outputs are mapped back: each reported track carries the image box of its
detection (coasting tracks the last one) and its ground position. The measurement noise is
one scalar for all detections — unlike the ground SORT, the full back-projection covariance
is not used.
"""

from __future__ import annotations

import inspect
from typing import Any

import numpy as np

from trackers.gallery import GallerySpec
from trackers.ground_sort import GroundTracker
from trackers.rbpf import RBPFTracker
from trackers.types import Detections, GallerySnapshot, TrackFrame

#: Pseudo-pixels per metre of the metric image the filter sees.
SCALE = 100.0
_ASPECT = 0.41


class GroundRBPFTracker(GroundTracker):
    """RBPF with its position model on the ground plane (see the module docstring).

    Parameters
    ----------
    ground_sigma : float
        Position measurement std, m.
    ground_accel : float
        White-acceleration std, m/s².
    ground_init_vel : float
        Initial velocity std, m/s.
    pseudo_height : float
        Height of the constant pseudo-box, m (sets the unit of the filter's noises).
    foot_sigma_u, foot_sigma_v, max_range, foot_offset : float
        Back-projection settings (:class:`trackers.ground_sort.GroundSortTracker`).
    rng : numpy.random.Generator, optional
        The filter's random stream.
    **params
        Every other :class:`trackers.rbpf.RBPFTracker` parameter.
    """

    def __init__(
        self,
        ground_sigma: float = 0.25,
        ground_accel: float = 1.0,
        ground_init_vel: float = 1.5,
        pseudo_height: float = 1.7,
        foot_sigma_u: float = 0.05,
        foot_sigma_v: float = 0.06,
        max_range: float = 60.0,
        foot_offset: float = 0.25,
        rng: np.random.Generator | None = None,
        **params: Any,
    ) -> None:
        super().__init__(rng)
        if min(ground_sigma, ground_accel, ground_init_vel, pseudo_height) <= 0:
            raise ValueError("ground_sigma, ground_accel, ground_init_vel, pseudo_height > 0")
        self.pseudo_height = float(pseudo_height)
        self.foot_sigma_u, self.foot_sigma_v = float(foot_sigma_u), float(foot_sigma_v)
        self.max_range, self.foot_offset = float(max_range), float(foot_offset)
        self.sigma = float(ground_sigma)
        self.inner = RBPFTracker(
            meas_pos=ground_sigma / pseudo_height,
            accel=ground_accel / pseudo_height,
            init_vel=ground_init_vel / pseudo_height,
            rng=self.rng,
            **params,
        )
        self.reset()

    def reset(self) -> None:
        """Forget every track."""
        self.inner.reset()
        self.dropped: dict[str, int] = {}
        self.reported_ground = np.zeros((0, 2))
        self._ids = np.zeros(0, np.int64)
        self._x = np.zeros((0, 4))
        self._P = np.zeros((0, 4, 4))
        self._last_box: dict[int, np.ndarray] = {}
        self.clear_views()

    def _pseudo(self, detections: Detections) -> tuple[Detections, np.ndarray]:
        rows = np.arange(len(detections))
        m = self.measure(detections, rows)
        rows = rows[m.valid]
        h = self.pseudo_height * SCALE
        c = m.xy[m.valid] * SCALE
        boxes = np.column_stack(
            [
                c[:, 0] - 0.5 * _ASPECT * h,
                c[:, 1] - 0.5 * h,
                np.full(len(c), _ASPECT * h),
                np.full(len(c), h),
            ]
        )
        sub = detections.subset(rows)
        return Detections(boxes, sub.scores, sub.features, sub.keypoints), rows

    def step(self, detections: Detections, dt: float) -> TrackFrame:
        """Advance one frame of ``dt`` seconds."""
        pseudo, rows = self._pseudo(detections)
        out = self.inner.step(pseudo, dt)
        det = np.where(out.det_index >= 0, rows[np.maximum(out.det_index, 0)], -1)
        boxes = np.empty((len(out), 4))
        for i, (tid, d) in enumerate(zip(out.track_ids.tolist(), det.tolist(), strict=True)):
            if d >= 0:
                self._last_box[tid] = detections.boxes[d]
            boxes[i] = self._last_box.get(tid, np.zeros(4))
        xy = (
            np.column_stack(
                [out.boxes[:, 0] + 0.5 * out.boxes[:, 2], out.boxes[:, 1] + 0.5 * out.boxes[:, 3]]
            )
            / SCALE
        )
        self.reported_ground = xy
        self._ids, self._x = out.track_ids.copy(), np.zeros((len(out), 4))
        self._x[:, :2] = xy
        self._P = np.broadcast_to(np.eye(4) * self.sigma**2, (len(out), 4, 4)).copy()
        return TrackFrame(out.track_ids, boxes, det)

    def gallery(self) -> GallerySnapshot:
        """The filter's galleries (their boxes are pseudo-boxes)."""
        return self.inner.gallery()

    def gallery_spec(self) -> GallerySpec:
        """The inner filter's gallery representation."""
        return self.inner.gallery_spec()


def _signature() -> inspect.Signature:
    own = [
        p
        for p in inspect.signature(GroundRBPFTracker.__init__).parameters.values()
        if p.kind is not p.VAR_KEYWORD and p.name not in ("self", "rng")
    ]
    skip = {"meas_pos", "accel", "init_vel", "rng", "self"}
    inner = [
        p.replace(kind=p.KEYWORD_ONLY)
        for p in inspect.signature(RBPFTracker.__init__).parameters.values()
        if p.name not in skip
    ]
    rng = inspect.Parameter("rng", inspect.Parameter.KEYWORD_ONLY, default=None)
    return inspect.Signature([*[p.replace(kind=p.KEYWORD_ONLY) for p in own], *inner, rng])


GroundRBPFTracker.__signature__ = _signature()  # type: ignore[attr-defined]
