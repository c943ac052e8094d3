"""Boxes to crop: the rows of a MOTChallenge ``gt.txt`` or ``det.txt`` as arrays.

Each row keeps its 0-based data row in the source file (``row``), the key by which
features are cached and replayed (it matches ``simnet.datasets.tables.BoxTable.source_row``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from analysis.motio import MotFormatError, read_mot_file
from simnet.errors import InputError


@dataclass(frozen=True)
class BoxRows:
    """Boxes of one camera in file order.

    Attributes
    ----------
    frame : ndarray, shape (n,), int64
        1-based frame numbers.
    row : ndarray, shape (n,), int64
        0-based data row in the source file.
    ids : ndarray, shape (n,), int64
        Identity (ground truth) or -1 (detections).
    boxes : ndarray, shape (n, 4), float64
        ``left, top, width, height`` px.
    score : ndarray, shape (n,), float64
        Column 7 (detector score, or the ground truth's flag).
    path : str
        File the rows came from.
    """

    frame: np.ndarray
    row: np.ndarray
    ids: np.ndarray
    boxes: np.ndarray
    score: np.ndarray
    path: str = ""

    def __len__(self) -> int:
        return len(self.frame)

    def select(self, mask: np.ndarray) -> BoxRows:
        """Rows picked by a boolean mask or an index array (order kept)."""
        return BoxRows(
            self.frame[mask], self.row[mask], self.ids[mask], self.boxes[mask],
            self.score[mask], self.path,
        )  # fmt: skip


def read_boxes(path: str | Path) -> BoxRows:
    """All rows of a MOTChallenge text file.

    Raises
    ------
    InputError
        If the file is missing or malformed (names the file, line and column).
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("file not found", file=path)
    try:
        data = read_mot_file(path)
    except MotFormatError as exc:
        raise InputError(exc.reason, file=exc.file, line=exc.line, key=exc.field) from None
    return BoxRows(
        frame=data[:, 0].astype(np.int64),
        row=np.arange(len(data), dtype=np.int64),
        ids=data[:, 1].astype(np.int64),
        boxes=np.ascontiguousarray(data[:, 2:6]),
        score=data[:, 6].copy(),
        path=str(path),
    )


def sequence_boxes(seq_dir: str | Path, source: str = "gt") -> BoxRows:
    """``gt/gt.txt`` (``source="gt"``) or ``det/det.txt`` (``"det"``) of a sequence folder."""
    if source not in ("gt", "det"):
        raise InputError(f"box source must be 'gt' or 'det', got {source!r}", key="source")
    return read_boxes(Path(seq_dir) / source / f"{source}.txt")
