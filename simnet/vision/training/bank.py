"""Labelled person crops from ground truth: the training (and study) material.

Identities are per sequence in MOTChallenge files; a bank gives every (sequence, person)
pair its own contiguous label ``0 .. C-1``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from simnet.vision.boxes import sequence_boxes
from simnet.vision.crops import crop_boxes
from simnet.vision.frames import open_frames


@dataclass(frozen=True)
class CropBank:
    """Crops with identity labels.

    Attributes
    ----------
    crops : ndarray, shape (n, h, w, 3), uint8
        BGR crops of one size.
    labels : ndarray, shape (n,), int64
        Contiguous identity labels ``0 .. n_classes - 1``.
    person : ndarray, shape (n,), int64
        Identity in the source file.
    sequence : ndarray, shape (n,), int64
        Index into ``names``.
    frame, row : ndarray, shape (n,), int64
        1-based frame and 0-based file row of each crop.
    boxes : ndarray, shape (n, 4), float64
        Source boxes, ltwh px.
    names : tuple of str
        Sequence names.
    """

    crops: np.ndarray
    labels: np.ndarray
    person: np.ndarray
    sequence: np.ndarray
    frame: np.ndarray
    row: np.ndarray
    boxes: np.ndarray
    names: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.labels)

    @property
    def n_classes(self) -> int:
        """Number of distinct labels."""
        return int(self.labels.max()) + 1 if len(self.labels) else 0

    def select(self, mask: np.ndarray, relabel: bool = True) -> CropBank:
        """A subset (labels made contiguous again when ``relabel``)."""
        labels = self.labels[mask]
        if relabel:
            labels = np.unique(labels, return_inverse=True)[1].astype(np.int64)
        return CropBank(
            self.crops[mask], labels, self.person[mask], self.sequence[mask],
            self.frame[mask], self.row[mask], self.boxes[mask], self.names,
        )  # fmt: skip


def collect_crops(
    sequences: Sequence[str | Path],
    input_size: tuple[int, int],
    source: str = "gt",
    frame_step: int = 1,
    min_height: float = 0.0,
) -> CropBank:
    """Crops of every ground-truth box of some sequences.

    Parameters
    ----------
    sequences : sequence of path
        MOTChallenge sequence folders with images or a video.
    input_size : tuple of int
        ``(width, height)`` of the crops, px.
    source : str
        ``gt`` (identities needed for training).
    frame_step : int
        Use every ``frame_step``-th frame (1 = all).
    min_height : float
        Boxes shorter than this (px) are skipped.

    Returns
    -------
    CropBank
    """
    chunks: list[tuple[np.ndarray, ...]] = []
    names: list[str] = []
    for s, seq in enumerate(sequences):
        seq = Path(seq)
        names.append(seq.name)
        rows = sequence_boxes(seq, source)
        keep = (rows.boxes[:, 3] >= min_height) & ((rows.frame - 1) % frame_step == 0)
        rows = rows.select(keep)
        frames = open_frames(seq)
        try:
            for k, image in frames.iter_frames(np.unique(rows.frame)):
                m = np.flatnonzero(rows.frame == k)
                crops, _ = crop_boxes(image, rows.boxes[m], input_size)
                chunks.append(
                    (
                        crops,
                        rows.ids[m],
                        np.full(len(m), s),
                        rows.frame[m],
                        rows.row[m],
                        rows.boxes[m],
                    )
                )
        finally:
            frames.close()
    w, h = input_size
    if not chunks:
        empty = np.zeros(0, np.int64)
        return CropBank(
            np.zeros((0, h, w, 3), np.uint8), empty, empty, empty, empty, empty,
            np.zeros((0, 4)), tuple(names),
        )  # fmt: skip
    crops, person, seq_idx, frame, row, boxes = (
        np.concatenate(c) for c in zip(*chunks, strict=True)
    )
    key = seq_idx.astype(np.int64) * (int(person.max()) + 1) + person
    labels = np.unique(key, return_inverse=True)[1].astype(np.int64)
    return CropBank(
        crops, labels, person.astype(np.int64), seq_idx.astype(np.int64),
        frame.astype(np.int64), row.astype(np.int64), boxes, tuple(names),
    )  # fmt: skip
