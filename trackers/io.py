"""Reading MOTChallenge detection files into per-frame :class:`~trackers.types.Detections`.

``det.txt`` rows are ``frame, id, left, top, width, height, score[, x, y, z]`` with 1-based
frames. This reader is deliberately small so that ``trackers`` stays usable on its own::

    from trackers import make_tracker
    from trackers.io import read_detections
    tracker = make_tracker("sort")
    for frame, dets in read_detections("det/det.txt"):
        out = tracker.step(dets, dt=1 / 30)
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np

from trackers.types import Detections

_COLUMNS = ("frame", "id", "bb_left", "bb_top", "bb_width", "bb_height", "conf")


class DetectionFileError(ValueError):
    """A malformed detection file; the message names the file, line and field."""


def load_detection_rows(path: str | Path) -> np.ndarray:
    """All rows of a MOTChallenge detection file.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    ndarray, shape (n, 7), float64
        ``frame, id, left, top, width, height, score``.

    Raises
    ------
    DetectionFileError
        On a row with fewer than 7 fields, a non-numeric or non-finite value, a frame
        below 1, or a negative box size.
    """
    path = Path(path)
    rows: list[list[float]] = []
    for line_no, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        text = line.strip()
        if not text:
            continue
        fields = [f.strip() for f in text.replace(" ", ",").split(",") if f.strip()]
        if len(fields) < len(_COLUMNS):
            raise DetectionFileError(
                f"{path}:{line_no}: expected >= {len(_COLUMNS)} fields, got {len(fields)}"
            )
        values = []
        for name, field in zip(_COLUMNS, fields, strict=False):
            try:
                value = float(field)
            except ValueError:
                raise DetectionFileError(
                    f"{path}:{line_no}: {name}: not a number: {field!r}"
                ) from None
            if not np.isfinite(value):
                raise DetectionFileError(f"{path}:{line_no}: {name}: not finite: {field!r}")
            values.append(value)
        if values[0] < 1 or values[0] != int(values[0]):
            raise DetectionFileError(f"{path}:{line_no}: frame: must be an integer >= 1")
        if values[4] < 0 or values[5] < 0:
            raise DetectionFileError(f"{path}:{line_no}: bb_width/bb_height: must be >= 0")
        rows.append(values)
    return np.array(rows, dtype=np.float64).reshape(-1, len(_COLUMNS))


def read_detections(
    path: str | Path, last_frame: int | None = None
) -> Iterator[tuple[int, Detections]]:
    """Yield ``(frame, Detections)`` for every frame from 1 to the last, empty ones included.

    Parameters
    ----------
    path : str or Path
        A MOTChallenge ``det.txt``.
    last_frame : int, optional
        Continue with empty frames up to this frame (e.g. the sequence length).
    """
    rows = load_detection_rows(path)
    frames = rows[:, 0].astype(np.int64)
    end = max(int(frames.max()) if len(frames) else 0, last_frame or 0)
    order = np.argsort(frames, kind="stable")
    rows, frames = rows[order], frames[order]
    starts = np.searchsorted(frames, np.arange(1, end + 2))
    for f in range(1, end + 1):
        block = rows[starts[f - 1] : starts[f]]
        yield f, Detections(block[:, 2:6], block[:, 6])
