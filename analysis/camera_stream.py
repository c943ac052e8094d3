"""Every tracking metric of one camera of a run, from its rows in windows of frames.

A camera's truth and track rows come as windows of consecutive whole frames
(:func:`analysis.windows.frame_windows`). Pass 1 aligns each window (same-frame IoUs) and
scores CLEAR MOT and identity with the local track ids and, for the multi-camera figures,
with every global id column, and gathers HOTA's alignment sums; pass 2 aligns each window
again for HOTA's matching. Memory is bounded by a window and by per-identity state, not by
the length of the run, and the figures equal the whole-sequence computation
(:func:`analysis.evaluate.evaluate_aligned`, :func:`analysis.multicam.multicam_part`) bit
for bit.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.clear_stream import ClearStream, IdentityStream, LabelSlots
from analysis.evaluate import SequenceScore
from analysis.frames import AlignedSequence, align_sequence, keep_gt_rows
from analysis.hota_stream import HotaStream
from analysis.multicam import MulticamPart
from analysis.windows import WindowSource


def mot_rows(table: pd.DataFrame, id_column: str) -> np.ndarray:
    """(n, 10) MOTChallenge rows ``frame, id, left, top, width, height, 1, -1, -1, -1``."""
    out = np.full((len(table), 10), -1.0)
    out[:, 0] = table["frame"].to_numpy(np.float64)
    out[:, 1] = table[id_column].to_numpy(np.float64)
    out[:, 2:6] = table[["left", "top", "width", "height"]].to_numpy(np.float64)
    out[:, 6] = 1.0
    return out


def relabel_res(seq: AlignedSequence, res_rows: np.ndarray, ids: np.ndarray) -> AlignedSequence:
    """``seq`` with its tracker rows relabelled: the alignment of the same boxes, other ids.

    Parameters
    ----------
    seq : AlignedSequence
        Aligned from tracker rows ``res_rows`` (MOTChallenge, in their original order).
    res_rows : ndarray, shape (m, >=6)
    ids : ndarray, shape (m,), int64
        New identity of each of ``res_rows`` (duplicates within a frame allowed).
    """
    order = np.argsort(np.asarray(res_rows, np.float64)[:, 0], kind="stable")
    labels, index = np.unique(
        np.asarray(ids, np.float64).astype(np.int64)[order], return_inverse=True
    )
    return replace(seq, res_id=index.astype(np.int64), res_labels=labels)


class _IdScores:
    """CLEAR and identity of one id column (a tracker labelling of the same boxes)."""

    def __init__(self, threshold: float, folder: Path | None) -> None:
        self.slots = LabelSlots()
        self.clear = ClearStream(threshold, folder)
        self.identity = IdentityStream(threshold)

    def add(self, seq: AlignedSequence, gt: np.ndarray) -> np.ndarray:
        """Score one window (``gt``: slots of its truth rows); the tracker rows' slots."""
        res = self.slots.row_slots(seq.res_labels, seq.res_id)
        self.clear.add(seq, gt, res)
        self.identity.add(seq)
        return res


class CameraScorer:
    """One camera's scores, fed window by window (pass 1, then pass 2).

    Parameters
    ----------
    iou_threshold : float
        Minimum IoU of a CLEAR match / identity co-occurrence.
    id_columns : tuple of str
        Global id columns of the track rows scored for the multi-camera figures.
    min_visibility : float
        Ground-truth rows with ``visibility < min_visibility`` are not scored.
    folder : Path, optional
        Temporary folder for exactly summed match IoUs.
    """

    def __init__(
        self,
        iou_threshold: float = 0.5,
        id_columns: tuple[str, ...] = (),
        min_visibility: float = 0.0,
        folder: Path | None = None,
    ) -> None:
        self.threshold = iou_threshold
        self.min_visibility = min_visibility
        self.gt_slots = LabelSlots()
        self.local = _IdScores(iou_threshold, folder)
        self.hota = HotaStream(folder)
        self.global_ids = {c: _IdScores(iou_threshold, folder) for c in id_columns}

    def align(
        self, truth: pd.DataFrame, tracks: pd.DataFrame
    ) -> tuple[AlignedSequence, np.ndarray]:
        """The window's alignment with local track ids and its tracker rows.

        Raises
        ------
        analysis.frames.SequenceError
            On malformed rows or an identity twice in one frame.
        """
        if "visibility" in truth.columns and self.min_visibility > 0:
            truth = truth[truth["visibility"].to_numpy() >= self.min_visibility]
        res = mot_rows(tracks, "track_id")
        return align_sequence(keep_gt_rows(mot_rows(truth, "person_id")), res), res

    def first(self, truth: pd.DataFrame, tracks: pd.DataFrame) -> None:
        """Pass 1 over one window (truth and track rows of whole consecutive frames)."""
        seq, res = self.align(truth, tracks)
        gt = self.gt_slots.row_slots(seq.gt_labels, seq.gt_id)
        local = self.local.add(seq, gt)
        self.hota.first(seq, gt, local)
        for column, scores in self.global_ids.items():
            ids = tracks[column].to_numpy(np.int64)
            scores.add(relabel_res(seq, res, ids), gt)

    def second(self, truth: pd.DataFrame, tracks: pd.DataFrame) -> None:
        """Pass 2 over the same window: HOTA's matching."""
        seq, _ = self.align(truth, tracks)
        gt = self.gt_slots.row_slots(seq.gt_labels, seq.gt_id)
        self.hota.second(seq, gt, self.local.slots.row_slots(seq.res_labels, seq.res_id))

    def scores(self) -> dict[str, float]:
        """The camera's :data:`analysis.evaluate.METRIC_KEYS` scores."""
        gt_labels = self.gt_slots.labels()
        clear, _ = self.local.clear.result(gt_labels)
        return SequenceScore(
            clear=clear,
            identity=self.local.identity.counts(),
            hota=self.hota.result(gt_labels, self.local.slots.labels()),
            gt_ids=len(gt_labels),
            dets=self.local.clear.n_res,
            gt_dets=self.local.clear.n_gt,
        ).scores()

    def parts(self) -> dict[str, MulticamPart]:
        """Per global id column, the camera's contribution to the multi-camera scores."""
        gt_labels = self.gt_slots.labels()
        out = {}
        for column, s in self.global_ids.items():
            counts, cover = s.clear.result(gt_labels)
            out[column] = MulticamPart(
                counts, cover, s.identity.result(), s.clear.n_gt, s.clear.n_res
            )
        return out

    def close(self) -> None:
        """Remove the temporary files."""
        for s in (self.local, *self.global_ids.values()):
            s.clear.close()
        self.hota.close()


def score_camera(
    windows: WindowSource,
    scorer: CameraScorer,
    on_window: Callable[[pd.DataFrame, pd.DataFrame], None] | None = None,
) -> CameraScorer:
    """Run both passes of ``scorer`` over ``windows`` (``on_window`` also sees pass 1's)."""
    for truth, tracks in windows():
        scorer.first(truth, tracks)
        if on_window is not None:
            on_window(truth, tracks)
    if scorer.hota.finish_first():
        for truth, tracks in windows():
            scorer.second(truth, tracks)
    return scorer
