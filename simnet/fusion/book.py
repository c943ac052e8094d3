"""Node-side galleries built from any tracker's output (tracker-agnostic fusion).

A tracker reports, per output track, which detection it was matched to
(``TrackFrame.det_index``); the book averages those detections' features per
track, so every registered tracker can share galleries, whatever it keeps inside.
"""

from __future__ import annotations

import numpy as np

from trackers.types import Detections, GallerySnapshot, TrackFrame


class GalleryBook:
    """Running mean feature per local track (the ``mean`` representation).

    Parameters
    ----------
    max_age_frames : int
        Tracks not updated for this many frames are left out of snapshots.
    """

    def __init__(self, max_age_frames: int = 50) -> None:
        self.max_age = max_age_frames
        self._sum: dict[int, np.ndarray] = {}
        self._count: dict[int, int] = {}
        self._last: dict[int, tuple[int, np.ndarray]] = {}

    def update(self, frame: int, out: TrackFrame, dets: Detections) -> None:
        """Add this frame's matched detections' features to their tracks."""
        if dets.features is None or len(out) == 0:
            return
        matched = out.det_index >= 0
        for tid, di, box in zip(
            out.track_ids[matched], out.det_index[matched], out.boxes[matched], strict=True
        ):
            f = dets.features[di].astype(np.float64)
            key = int(tid)
            if key in self._sum:
                self._sum[key] += f
                self._count[key] += 1
            else:
                self._sum[key] = f.copy()
                self._count[key] = 1
            self._last[key] = (frame, box)

    def snapshot(self, frame: int) -> GallerySnapshot:
        """Galleries of tracks updated within ``max_age_frames`` of ``frame``."""
        keys = sorted(k for k, (f, _) in self._last.items() if frame - f <= self.max_age)
        if not keys:
            dim = len(next(iter(self._sum.values()))) if self._sum else 0
            return GallerySnapshot.empty(1, dim)
        means = np.stack([self._sum[k] / self._count[k] for k in keys])
        norms = np.linalg.norm(means, axis=1, keepdims=True)
        means = means / np.where(norms > 0, norms, 1.0)
        return GallerySnapshot(
            track_ids=np.array(keys, np.int64),
            bins=means[:, None, :].astype(np.float32),
            counts=np.array([[self._count[k]] for k in keys], np.int64),
            last_boxes=np.stack([self._last[k][1] for k in keys]),
            last_frames=np.array([self._last[k][0] for k in keys], np.int64),
            kind="mean",
        )

    def clear(self) -> None:
        """Forget everything (node restart)."""
        self._sum.clear()
        self._count.clear()
        self._last.clear()
