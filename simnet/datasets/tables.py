"""In-memory form of a recorded camera: boxes per frame, with sequence metadata."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np


def _column(values: np.ndarray | None, n: int, k: int = 1) -> np.ndarray:
    shape = (n,) if k == 1 else (n, k)
    if values is None:
        return np.full(shape, np.nan)
    return np.asarray(values, dtype=np.float64).reshape(shape)


@dataclass(frozen=True)
class BoxTable:
    """Boxes of one camera, sorted by frame (stable, so file order is kept within a frame).

    Attributes
    ----------
    frame : ndarray, shape (n,), int64
        1-based frame numbers.
    ids : ndarray, shape (n,), int64
        Identity (>= 1) for ground truth, -1 for detections.
    boxes : ndarray, shape (n, 4), float64
        ``left, top, width, height`` px.
    score : ndarray, shape (n,), float64
        Detector score (1 for ground truth).
    visibility : ndarray, shape (n,), float64
        Visible fraction, NaN where the file does not say.
    xy : ndarray, shape (n, 2), float64
        World ground-plane position, m, NaN where unknown.
    source_row : ndarray, shape (n,), int64
        0-based data row in the source file (aligns precomputed per-row features).
    rel_heading : ndarray, shape (n,), float64
        Heading relative to the camera, rad (0 = back view), NaN where unknown
        (see :mod:`simnet.datasets.orientation`).
    heading : ndarray, shape (n,), float64
        World heading, rad CCW from +x, NaN where unknown.
    velocity : ndarray, shape (n, 2), float64
        World velocity, m/s, NaN where unknown.
    """

    frame: np.ndarray
    ids: np.ndarray
    boxes: np.ndarray
    score: np.ndarray
    visibility: np.ndarray
    xy: np.ndarray
    source_row: np.ndarray
    rel_heading: np.ndarray | None = None
    heading: np.ndarray | None = None
    velocity: np.ndarray | None = None
    _starts: np.ndarray = field(init=False, repr=False, compare=False)
    _frames: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        frame = np.asarray(self.frame, dtype=np.int64).reshape(-1)
        n = len(frame)
        order = np.argsort(frame, kind="stable")
        cols = {
            "frame": frame,
            "ids": np.asarray(self.ids, dtype=np.int64).reshape(n),
            "boxes": np.asarray(self.boxes, dtype=np.float64).reshape(n, 4),
            "score": np.asarray(self.score, dtype=np.float64).reshape(n),
            "visibility": np.asarray(self.visibility, dtype=np.float64).reshape(n),
            "xy": np.asarray(self.xy, dtype=np.float64).reshape(n, 2),
            "source_row": np.asarray(self.source_row, dtype=np.int64).reshape(n),
            "rel_heading": _column(self.rel_heading, n),
            "heading": _column(self.heading, n),
            "velocity": _column(self.velocity, n, 2),
        }
        for name, value in cols.items():
            object.__setattr__(self, name, np.ascontiguousarray(value[order]))
        frames, starts = np.unique(self.frame, return_index=True)
        object.__setattr__(self, "_frames", frames)
        object.__setattr__(self, "_starts", np.append(starts, n))

    @classmethod
    def build(
        cls,
        frame: np.ndarray,
        boxes: np.ndarray,
        ids: np.ndarray | None = None,
        score: np.ndarray | None = None,
        visibility: np.ndarray | None = None,
        xy: np.ndarray | None = None,
        source_row: np.ndarray | None = None,
    ) -> BoxTable:
        """A table with defaults for the optional columns (ids -1, score 1, NaN elsewhere)."""
        n = len(np.asarray(frame).reshape(-1))
        return cls(
            frame=frame,
            ids=np.full(n, -1) if ids is None else ids,
            boxes=boxes,
            score=np.ones(n) if score is None else score,
            visibility=np.full(n, np.nan) if visibility is None else visibility,
            xy=np.full((n, 2), np.nan) if xy is None else xy,
            source_row=np.arange(n) if source_row is None else source_row,
        )

    @classmethod
    def empty(cls) -> BoxTable:
        return cls.build(np.zeros(0, np.int64), np.zeros((0, 4)))

    def __len__(self) -> int:
        return len(self.frame)

    @property
    def frames(self) -> np.ndarray:
        """Distinct frames with at least one box, ascending."""
        return self._frames

    def at(self, frame: int) -> slice:
        """Row slice of ``frame`` (empty when the frame has no boxes)."""
        i = int(np.searchsorted(self._frames, frame))
        if i < len(self._frames) and self._frames[i] == frame:
            return slice(int(self._starts[i]), int(self._starts[i + 1]))
        return slice(0, 0)

    def select(self, rows: np.ndarray) -> BoxTable:
        """The rows picked by a boolean mask or index array (re-sorted by frame)."""
        return BoxTable(
            self.frame[rows],
            self.ids[rows],
            self.boxes[rows],
            self.score[rows],
            self.visibility[rows],
            self.xy[rows],
            self.source_row[rows],
            self.rel_heading[rows],
            self.heading[rows],
            self.velocity[rows],
        )

    def with_columns(self, **columns: np.ndarray) -> BoxTable:
        """A copy with some columns replaced (same row order)."""
        return replace(self, **columns)

    @property
    def identities(self) -> np.ndarray:
        """Distinct ids (>= 0), ascending."""
        return np.unique(self.ids[self.ids >= 0])

    @property
    def has_world(self) -> bool:
        """Whether any row has a world position."""
        return bool(np.isfinite(self.xy).all(axis=1).any())


@dataclass(frozen=True)
class Sequence:
    """One recorded (or virtual) camera.

    Attributes
    ----------
    name : str
        Camera name (a sequence folder name, ``camera2``, ...).
    fps : float
        Frames per second.
    n_frames : int
        Number of frames (frame numbers run 1..n_frames).
    width, height : int
        Image size, px.
    gt : BoxTable
        Ground truth kept for evaluation (filtered as the official evaluation does).
    det : BoxTable or None
        Public detections, if the dataset has them.
    ignored : BoxTable
        Ground truth the official evaluation ignores (zero-marked rows; MOT16/17 distractor
        classes). Detections matching these are not clutter in the official sense.
    time_offset : float
        Time of frame 1, s (synchronises the cameras of a multi-camera dataset).
    path : str
        Where it was read from.
    """

    name: str
    fps: float
    n_frames: int
    width: int
    height: int
    gt: BoxTable
    det: BoxTable | None = None
    ignored: BoxTable = field(default_factory=BoxTable.empty)
    time_offset: float = 0.0
    path: str = ""

    def frame_time(self, frame: int | np.ndarray) -> float | np.ndarray:
        """Time of ``frame`` (1-based), s."""
        return self.time_offset + (np.asarray(frame) - 1) / self.fps

    def frame_at(self, t: float) -> int:
        """The frame nearest to time ``t`` s (may lie outside 1..n_frames)."""
        return int(np.floor((t - self.time_offset) * self.fps + 0.5)) + 1
