"""Core data types shared by trackers, the simulator and the analysis code.

All boxes are ``(left, top, width, height)`` in pixels; keypoints are ordered
(right shoulder, left shoulder, right hip, left hip) × (x, y, confidence) in
image coordinates with x to the right and y down.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

KEYPOINT_NAMES: tuple[str, ...] = ("r_shoulder", "l_shoulder", "r_hip", "l_hip")


@dataclass(frozen=True)
class Detections:
    """The detections of one camera frame, as a tracker may see them (never truth).

    Attributes
    ----------
    boxes : ndarray, shape (n, 4), float64
        ``left, top, width, height`` in pixels.
    scores : ndarray, shape (n,), float64
        Detector confidence.
    features : ndarray, shape (n, D), float32, or None
        Appearance (re-ID) features, unit norm by convention.
    keypoints : ndarray, shape (n, 4, 3), float64, or None
        (Rs, Ls, Rh, Lh) × (x, y, conf).
    """

    boxes: np.ndarray
    scores: np.ndarray
    features: np.ndarray | None = None
    keypoints: np.ndarray | None = None

    def __post_init__(self) -> None:
        boxes = np.asarray(self.boxes, dtype=np.float64).reshape(-1, 4)
        object.__setattr__(self, "boxes", boxes)
        object.__setattr__(self, "scores", np.asarray(self.scores, dtype=np.float64).reshape(-1))
        if len(self.scores) != len(boxes):
            raise ValueError(f"scores has {len(self.scores)} rows, boxes has {len(boxes)}")
        if self.features is not None:
            feats = np.asarray(self.features, dtype=np.float32)
            if feats.ndim != 2 or len(feats) != len(boxes):
                raise ValueError(f"features must be (n, D) with n={len(boxes)}, got {feats.shape}")
            object.__setattr__(self, "features", feats)
        if self.keypoints is not None:
            kps = np.asarray(self.keypoints, dtype=np.float64)
            if kps.shape != (len(boxes), 4, 3):
                raise ValueError(f"keypoints must be ({len(boxes)}, 4, 3), got {kps.shape}")
            object.__setattr__(self, "keypoints", kps)

    def __len__(self) -> int:
        return len(self.boxes)

    @classmethod
    def empty(cls, feature_dim: int | None = None, keypoints: bool = False) -> Detections:
        """An empty frame, optionally with zero-row feature / keypoint arrays."""
        feats = None if feature_dim is None else np.zeros((0, feature_dim), np.float32)
        kps = np.zeros((0, 4, 3)) if keypoints else None
        return cls(np.zeros((0, 4)), np.zeros(0), feats, kps)

    def subset(self, index: np.ndarray) -> Detections:
        """Rows selected by a boolean mask or an integer index array."""
        return Detections(
            self.boxes[index],
            self.scores[index],
            None if self.features is None else self.features[index],
            None if self.keypoints is None else self.keypoints[index],
        )


@dataclass(frozen=True)
class TrackFrame:
    """A tracker's output for one frame.

    Attributes
    ----------
    track_ids : ndarray, shape (k,), int64
        Local track ids, unique within the frame, stable across frames.
    boxes : ndarray, shape (k, 4), float64
        ``left, top, width, height`` in pixels.
    det_index : ndarray, shape (k,), int64
        Row of the input detection assigned to the track this frame, -1 if none
        (the track is coasting).
    """

    track_ids: np.ndarray
    boxes: np.ndarray
    det_index: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))

    def __post_init__(self) -> None:
        ids = np.asarray(self.track_ids, dtype=np.int64).reshape(-1)
        object.__setattr__(self, "track_ids", ids)
        object.__setattr__(self, "boxes", np.asarray(self.boxes, np.float64).reshape(-1, 4))
        det = np.asarray(self.det_index, dtype=np.int64).reshape(-1)
        if len(det) == 0 and len(ids):
            det = np.full(len(ids), -1, np.int64)
        object.__setattr__(self, "det_index", det)
        if not (len(ids) == len(self.boxes) == len(det)):
            raise ValueError("track_ids, boxes and det_index must have the same length")

    def __len__(self) -> int:
        return len(self.track_ids)

    @classmethod
    def empty(cls) -> TrackFrame:
        return cls(np.zeros(0, np.int64), np.zeros((0, 4)), np.zeros(0, np.int64))


@dataclass(frozen=True)
class GallerySnapshot:
    """Appearance galleries of a tracker's current tracks, batched.

    This is what a node shares with its neighbours (fusion) and never exposes
    particles or Kalman state.

    Attributes
    ----------
    track_ids : ndarray, shape (k,), int64
    bins : ndarray, shape (k, L, D), float32
        Per-track, per-bin mean feature (zeros where a bin is empty).
    counts : ndarray, shape (k, L), int64
        Number of features averaged into each bin.
    last_boxes : ndarray, shape (k, 4), float64
        Last estimated box of each track.
    last_frames : ndarray, shape (k,), int64
        Frame at which each track was last updated by a detection.
    kind : str
        Gallery kind (``full``, ``mean``, ``random``, ``orientation``).
    mean : ndarray, shape (k, D), float32, optional
        Running mean of all of each track's features (undefined-S2T ones included), when
        the tracker keeps it.
    n_mean : ndarray, shape (k,), int64, optional
        Features averaged into ``mean``.
    """

    track_ids: np.ndarray
    bins: np.ndarray
    counts: np.ndarray
    last_boxes: np.ndarray
    last_frames: np.ndarray
    kind: str = "mean"
    mean: np.ndarray | None = None
    n_mean: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.track_ids)

    @classmethod
    def empty(cls, n_bins: int = 1, dim: int = 0, kind: str = "mean") -> GallerySnapshot:
        return cls(
            np.zeros(0, np.int64),
            np.zeros((0, n_bins, dim), np.float32),
            np.zeros((0, n_bins), np.int64),
            np.zeros((0, 4)),
            np.zeros(0, np.int64),
            kind,
        )
