"""CLEAR MOT metrics (Bernardin & Stiefelhagen 2008) as MOTChallenge / TrackEval compute them.

Per frame, ground truth and tracker boxes are matched one to one by the Hungarian algorithm on
IoU, pairs below the threshold excluded, with a bonus of 1000 for keeping the pair matched in
the previous scored frame (so continuity wins first, IoU second). A "scored frame" is one with
both ground truth and tracker rows; TrackEval skips other frames without resetting the
continuity state, and so do we.

Only frames where some row has two or more candidate pairs need the Hungarian algorithm; in
all other frames every candidate pair is matched. Counting (IDSW, Frag, MT/PT/ML) is vectorized
over all matches.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from analysis.frames import AlignedSequence, conflict_frames
from analysis.iou import EPS

CONTINUITY_BONUS = 1000.0
"""Score added to the pair matched in the previous scored frame (TrackEval's value)."""


@dataclass(frozen=True)
class ClearCounts:
    """Raw CLEAR counts of one sequence (or a sum of sequences).

    Attributes
    ----------
    tp, fn, fp, idsw, frag : int
        Matches, misses, false positives, identity switches, fragmentations.
    mt, pt, ml : int
        Ground-truth identities tracked for > 80 %, 20-80 %, < 20 % of their frames.
    motp_sum : float
        Sum of the IoU of all matches.
    """

    tp: int = 0
    fn: int = 0
    fp: int = 0
    idsw: int = 0
    frag: int = 0
    mt: int = 0
    pt: int = 0
    ml: int = 0
    motp_sum: float = 0.0
    trivial: bool = False
    """True when the tracker or the ground truth is empty (TrackEval then reports MOTA = 0)."""

    def __add__(self, other: ClearCounts) -> ClearCounts:
        return ClearCounts(
            self.tp + other.tp,
            self.fn + other.fn,
            self.fp + other.fp,
            self.idsw + other.idsw,
            self.frag + other.frag,
            self.mt + other.mt,
            self.pt + other.pt,
            self.ml + other.ml,
            self.motp_sum + other.motp_sum,
            False,
        )

    def scores(self) -> dict[str, float]:
        """MOTA, MOTP, Recall, Precision and the counts, as TrackEval defines them.

        MOTA = (TP - FP - IDSW) / (TP + FN), MOTP = mean IoU of matches, each denominator
        clamped to at least 1. For a sequence whose tracker output or ground truth is empty,
        TrackEval returns before computing the ratios, so MOTA, MOTP, Recall and Precision are
        0 (even for an all-false-positive sequence); sums of sequences are computed normally.
        """
        n_gt = self.tp + self.fn
        if self.trivial:
            mota = motp = recall = precision = 0.0
        else:
            mota = (self.tp - self.fp - self.idsw) / max(1.0, n_gt)
            motp = self.motp_sum / max(1.0, self.tp)
            recall = self.tp / max(1.0, n_gt)
            precision = self.tp / max(1.0, self.tp + self.fp)
        return {
            "MOTA": float(mota),
            "MOTP": float(motp),
            "FP": self.fp,
            "FN": self.fn,
            "IDSW": self.idsw,
            "Frag": self.frag,
            "MT": self.mt,
            "PT": self.pt,
            "ML": self.ml,
            "Recall": float(recall),
            "Precision": float(precision),
        }


def _solve_frame(
    seq: AlignedSequence, k: int, prev: np.ndarray | None, threshold: float
) -> np.ndarray:
    """Matched pair indices of conflicting frame ``k`` given the previous frame's matches."""
    prev_map: dict[int, int] = {}
    if prev is not None and len(prev):
        prev_map = dict(
            zip(
                seq.gt_id[seq.pair_gt[prev]].tolist(),
                seq.res_id[seq.pair_res[prev]].tolist(),
                strict=True,
            )
        )
    return solve_frame(seq, k, prev_map, seq.gt_id, seq.res_id, threshold)


def solve_frame(
    seq: AlignedSequence,
    k: int,
    prev_map: dict[int, int],
    gt_ids: np.ndarray,
    res_ids: np.ndarray,
    threshold: float,
) -> np.ndarray:
    """Matched pair indices of frame ``k`` with a continuity bonus for last frame's pairs.

    Parameters
    ----------
    seq : AlignedSequence
    k : int
        Frame index into ``seq.frames``.
    prev_map : dict of int to int
        Ground-truth id to the tracker id it was matched to in the previous scored frame.
    gt_ids, res_ids : ndarray, shape (G,) / (R,), int64
        The identity of each of ``seq``'s rows in the ids of ``prev_map`` (any labelling in
        which equal ids mean the same identity).
    threshold : float
        Minimum IoU of a match.

    Returns
    -------
    ndarray, shape (m,), int64
    """
    sim, flat = seq.block(k, seq.pair_iou)
    g0, g1 = seq.gt_start[k], seq.gt_start[k + 1]
    r0, r1 = seq.res_start[k], seq.res_start[k + 1]
    frame_gt, frame_res = gt_ids[g0:g1], res_ids[r0:r1]
    prev_res = np.full(len(frame_gt), -1, dtype=np.int64)
    if prev_map:
        prev_res = np.array([prev_map.get(g, -1) for g in frame_gt.tolist()], dtype=np.int64)
    score = CONTINUITY_BONUS * (frame_res[np.newaxis, :] == prev_res[:, np.newaxis]) + sim
    score[sim < threshold - EPS] = 0.0
    rows, cols = linear_sum_assignment(-score)
    ok = score[rows, cols] > EPS
    return seq.pairs_at(k, flat, rows[ok], cols[ok])


def clear_matches(seq: AlignedSequence, threshold: float = 0.5) -> np.ndarray:
    """Indices of the matched pairs (into ``seq.pair_*``), ordered by frame then gt row.

    Parameters
    ----------
    seq : AlignedSequence
    threshold : float
        Minimum IoU of a match (inclusive up to machine epsilon, as TrackEval).

    Returns
    -------
    ndarray, shape (M,), int64
    """
    candidate = seq.pair_iou >= threshold - EPS
    conflict = conflict_frames(seq, candidate)
    pair_frame = seq.pair_frame()
    matched = candidate & ~conflict[pair_frame]
    scored = np.flatnonzero((seq.gt_count() > 0) & (seq.res_count() > 0))
    for k in np.flatnonzero(conflict):
        pos = np.searchsorted(scored, k)
        prev = None
        if pos > 0:
            j = scored[pos - 1]
            block = np.arange(seq.pair_start[j], seq.pair_start[j + 1])
            prev = block[matched[block]]
        matched[_solve_frame(seq, int(k), prev, threshold)] = True
    return np.flatnonzero(matched)


def _run_starts(keys: np.ndarray, steps: np.ndarray) -> np.ndarray:
    """For items sorted by (key, step): True where a new key starts or the step is not +1."""
    new = np.ones(len(keys), dtype=bool)
    new[1:] = (keys[1:] != keys[:-1]) | (steps[1:] != steps[:-1] + 1)
    return new


@dataclass(frozen=True)
class Coverage:
    """How much of each ground-truth identity a tracker covered (the basis of MT/PT/ML).

    Attributes
    ----------
    labels : ndarray, shape (n,), int64
        Original ground-truth identity of each entry.
    gt_frames : ndarray, shape (n,), int64
        Ground-truth boxes of that identity.
    tracked : ndarray, shape (n,), int64
        Of those, the boxes matched by the tracker.
    """

    labels: np.ndarray
    gt_frames: np.ndarray
    tracked: np.ndarray

    @staticmethod
    def concat(parts: list[Coverage]) -> Coverage:
        """Sum the coverage of several sequences per identity (identities merged by label)."""
        if not parts:
            empty = np.zeros(0, dtype=np.int64)
            return Coverage(empty, empty, empty)
        labels = np.concatenate([p.labels for p in parts])
        uniq, inv = np.unique(labels, return_inverse=True)
        gt = np.bincount(inv, np.concatenate([p.gt_frames for p in parts]), len(uniq))
        tr = np.bincount(inv, np.concatenate([p.tracked for p in parts]), len(uniq))
        return Coverage(uniq, gt.astype(np.int64), tr.astype(np.int64))

    def mt_pt_ml(self) -> tuple[int, int, int]:
        """Identities tracked for > 80 %, 20-80 % and < 20 % of their boxes."""
        ratio = self.tracked / np.maximum(self.gt_frames, 1)
        n_mt = int(np.count_nonzero(ratio > 0.8))
        n_pt = int(np.count_nonzero(ratio >= 0.2)) - n_mt
        return n_mt, n_pt, len(ratio) - n_mt - n_pt


def clear_counts(seq: AlignedSequence, threshold: float = 0.5) -> ClearCounts:
    """CLEAR MOT counts of one aligned sequence.

    Parameters
    ----------
    seq : AlignedSequence
    threshold : float
        Minimum IoU of a match.

    Returns
    -------
    ClearCounts
    """
    return clear_counts_and_coverage(seq, threshold)[0]


def clear_counts_and_coverage(
    seq: AlignedSequence, threshold: float = 0.5
) -> tuple[ClearCounts, Coverage]:
    """CLEAR MOT counts of one aligned sequence and the per-identity coverage behind MT/PT/ML.

    Parameters
    ----------
    seq : AlignedSequence
    threshold : float
        Minimum IoU of a match.

    Returns
    -------
    ClearCounts, Coverage
    """
    gt_frames = np.bincount(seq.gt_id, minlength=seq.n_gt_ids)
    if seq.n_res == 0 or seq.n_gt == 0:
        cover = Coverage(seq.gt_labels, gt_frames, np.zeros_like(gt_frames))
        return ClearCounts(fn=seq.n_gt, fp=seq.n_res, ml=seq.n_gt_ids, trivial=True), cover
    m = clear_matches(seq, threshold)
    mg = seq.gt_id[seq.pair_gt[m]]
    mt = seq.res_id[seq.pair_res[m]]
    scored = (seq.gt_count() > 0) & (seq.res_count() > 0)
    step = (np.cumsum(scored) - 1)[seq.pair_frame()[m]]
    order = np.argsort(mg, kind="stable")
    g_sorted, t_sorted, s_sorted = mg[order], mt[order], step[order]
    same_g = np.zeros(len(m), dtype=bool)
    same_g[1:] = g_sorted[1:] == g_sorted[:-1]
    idsw = int(np.count_nonzero(same_g[1:] & (t_sorted[1:] != t_sorted[:-1])))
    runs = int(np.count_nonzero(_run_starts(g_sorted, s_sorted)))
    frag = runs - len(np.unique(mg))
    cover = Coverage(seq.gt_labels, gt_frames, np.bincount(mg, minlength=seq.n_gt_ids))
    n_mt, n_pt, n_ml = cover.mt_pt_ml()
    counts = ClearCounts(
        tp=len(m),
        fn=seq.n_gt - len(m),
        fp=seq.n_res - len(m),
        idsw=idsw,
        frag=frag,
        mt=n_mt,
        pt=n_pt,
        ml=n_ml,
        motp_sum=float(seq.pair_iou[m].sum()),
    )
    return counts, cover
