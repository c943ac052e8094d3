"""Per-frame alignment of ground truth and tracker output, shared by all metric families.

:func:`align_sequence` sorts both row sets by frame (stably, so the order within a frame is the
file order, as in TrackEval), relabels identities to contiguous indices and computes the IoU of
every same-frame (ground truth, tracker) pair once, in chunks of frames so memory stays bounded.
Only overlapping pairs (IoU > 0) are kept, frame by frame, then by ground-truth row, then by
tracker row; :meth:`AlignedSequence.block` rebuilds a frame's full ``(n_gt, n_res)`` matrix
(zeros elsewhere, exactly TrackEval's similarity matrix).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from analysis.iou import iou_pairs


class SequenceError(ValueError):
    """Ground truth or tracker rows that cannot be scored (e.g. an id twice in one frame).

    Attributes
    ----------
    source : str
        ``"ground truth"`` or ``"tracker output"``: which input is at fault.
    """

    def __init__(self, message: str, source: str) -> None:
        self.source = source
        super().__init__(f"{source}: {message}")


@dataclass(frozen=True)
class AlignedSequence:
    """Ground truth and tracker rows of one sequence aligned per frame.

    Attributes
    ----------
    gt_id, res_id : ndarray, shape (G,) / (R,), int64
        Contiguous identity index of each row (0 .. n_gt_ids-1 / n_res_ids-1), rows sorted by
        frame.
    gt_labels, res_labels : ndarray, shape (n_gt_ids,) / (n_res_ids,), int64
        Original identity of each index.
    frames : ndarray, shape (F,), int64
        Frames holding a ground-truth or a tracker row, ascending.
    gt_start, res_start : ndarray, shape (F + 1,), int64
        Rows of frame ``frames[k]`` are ``gt_start[k]:gt_start[k+1]`` (likewise for res).
    pair_gt, pair_res : ndarray, shape (P,), int64
        Row indices of every overlapping same-frame pair.
    pair_iou : ndarray, shape (P,), float64
        IoU of each pair (> 0).
    pair_start : ndarray, shape (F + 1,), int64
        Pairs of frame ``frames[k]`` are ``pair_start[k]:pair_start[k+1]``.
    """

    gt_id: np.ndarray
    res_id: np.ndarray
    gt_labels: np.ndarray
    res_labels: np.ndarray
    frames: np.ndarray
    gt_start: np.ndarray
    res_start: np.ndarray
    pair_gt: np.ndarray
    pair_res: np.ndarray
    pair_iou: np.ndarray
    pair_start: np.ndarray

    @property
    def n_gt_ids(self) -> int:
        return len(self.gt_labels)

    @property
    def n_res_ids(self) -> int:
        return len(self.res_labels)

    @property
    def n_gt(self) -> int:
        return len(self.gt_id)

    @property
    def n_res(self) -> int:
        return len(self.res_id)

    def gt_count(self) -> np.ndarray:
        """Ground-truth rows per frame, shape (F,)."""
        return np.diff(self.gt_start)

    def res_count(self) -> np.ndarray:
        """Tracker rows per frame, shape (F,)."""
        return np.diff(self.res_start)

    def pair_frame(self) -> np.ndarray:
        """Frame index (into ``frames``) of each pair, shape (P,)."""
        return np.repeat(np.arange(len(self.frames)), np.diff(self.pair_start))

    def block(self, k: int, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Full matrix of frame index ``k`` from per-pair ``values`` (0 where boxes are apart).

        Returns
        -------
        matrix : ndarray, shape (n_gt_k, n_res_k), float64
        flat : ndarray, shape (p_k,), int64
            Flat position in ``matrix`` of each of the frame's pairs, ascending (pairs are
            stored in row-major order); see :meth:`pairs_at`.
        """
        g0, r0 = int(self.gt_start[k]), int(self.res_start[k])
        n_res = int(self.res_start[k + 1]) - r0
        p0, p1 = int(self.pair_start[k]), int(self.pair_start[k + 1])
        flat = (self.pair_gt[p0:p1] - g0) * n_res + (self.pair_res[p0:p1] - r0)
        matrix = np.zeros((int(self.gt_start[k + 1]) - g0, n_res))
        matrix.flat[flat] = values[p0:p1]
        return matrix, flat

    def pairs_at(self, k: int, flat: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Pair indices at matrix entries ``(rows, cols)`` of frame ``k``, -1 where none."""
        n_res = int(self.res_start[k + 1] - self.res_start[k])
        want = rows * n_res + cols
        pos = np.minimum(np.searchsorted(flat, want), max(len(flat) - 1, 0))
        found = (flat[pos] == want) if len(flat) else np.zeros(len(want), dtype=bool)
        return np.where(found, int(self.pair_start[k]) + pos, -1)


def keep_gt_rows(gt: np.ndarray) -> np.ndarray:
    """Ground-truth rows to score under the MOT15 convention (TrackEval, benchmark MOT15).

    MOT15 has no classes and no distractors: the only preprocessing is to drop rows whose
    ``conf`` column (index 6) truncates to 0 ("zero-marked", not to be considered).

    Parameters
    ----------
    gt : ndarray, shape (n, >=7) or (n, 6)
        MOTChallenge rows; with only 6 columns every row is kept.

    Returns
    -------
    ndarray, shape (m, k)
    """
    gt = np.asarray(gt, dtype=np.float64)
    if gt.ndim != 2 or gt.shape[1] < 7:
        return gt
    return gt[gt[:, 6].astype(np.int64) != 0]


def _check_rows(rows: np.ndarray, name: str) -> np.ndarray:
    rows = np.asarray(rows, dtype=np.float64)
    if rows.size == 0:
        return np.zeros((0, 6))
    if rows.ndim != 2 or rows.shape[1] < 6:
        raise SequenceError(f"expected MOTChallenge rows of shape (n, >=6), got {rows.shape}", name)
    if not np.isfinite(rows[:, :6]).all():
        raise SequenceError("frame, id and box columns must be finite", name)
    return rows


def _relabel(
    ids: np.ndarray, frames: np.ndarray, name: str, allow_duplicates: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Contiguous indices of ``ids``; rejects an identity seen twice in one frame."""
    labels, index = np.unique(ids, return_inverse=True)
    if len(ids) > 1 and not allow_duplicates:
        key = frames * (len(labels) + 1) + index
        uniq, counts = np.unique(key, return_counts=True)
        if (counts > 1).any():
            bad = uniq[np.argmax(counts > 1)]
            frame, ident = divmod(int(bad), len(labels) + 1)
            raise SequenceError(f"id {labels[ident]} appears more than once in frame {frame}", name)
    return index.astype(np.int64), labels


PAIR_CHUNK = 1 << 17
"""Most candidate (gt, res) pairs whose IoU is computed at once: temporaries of ~20 MB
whatever the sequence length (the chunks' results are sorted together, so any chunk size gives
the same pairs)."""


def _candidate_ranges(
    gt: np.ndarray, res: np.ndarray, res_start: np.ndarray, gt_frame_idx: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per gt row, the range of tracker rows (sorted by frame, then left edge) it may overlap.

    Two boxes overlap horizontally only if the tracker box's left edge lies in
    ``(gt_left - w_max, gt_right)``, ``w_max`` the widest tracker box; the ranges are found by
    binary search on a key ``frame * span + left`` (widened by a pixel on each side against
    rounding, and clipped to the gt row's frame, so they are a superset of the overlaps).

    Returns
    -------
    order : ndarray, shape (R,), int64
        Tracker rows sorted by frame, then left edge.
    lo, hi : ndarray, shape (G,), int64
        Candidates of gt row i are ``order[lo[i]:hi[i]]``.
    """
    n_frames = len(res_start) - 1
    res_frame_idx = np.repeat(np.arange(n_frames), np.diff(res_start))
    left = res[:, 2]
    order = np.lexsort((left, res_frame_idx))
    w_max = float(res[:, 4].max())
    g_left, g_right = gt[:, 2], gt[:, 2] + gt[:, 4]
    base = min(float(left.min()), float(g_left.min())) - w_max - 2.0
    span = max(float((left + res[:, 4]).max()), float(g_right.max())) - base + 2.0
    key = res_frame_idx[order] * span + (left[order] - base)
    f_off = gt_frame_idx * span - base
    lo = np.searchsorted(key, f_off + (g_left - w_max - 1.0), side="left")
    hi = np.searchsorted(key, f_off + (g_right + 1.0), side="right")
    lo = np.clip(lo, res_start[gt_frame_idx], res_start[gt_frame_idx + 1])
    hi = np.clip(hi, lo, res_start[gt_frame_idx + 1])
    return order.astype(np.int64), lo.astype(np.int64), hi.astype(np.int64)


def _width_classes(res: np.ndarray) -> list[np.ndarray]:
    """Tracker rows grouped by width within a factor of 2 (so a class's widest box bounds
    its search window tightly: a few wide boxes do not widen every gt row's window)."""
    w = res[:, 4]
    cls = np.floor(np.log2(np.maximum(w, 1.0))).astype(np.int64)
    return [np.flatnonzero(cls == c) for c in np.unique(cls)]


def _overlapping_pairs(
    gt: np.ndarray,
    res: np.ndarray,
    gt_start: np.ndarray,
    res_start: np.ndarray,
    gt_frame_idx: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Same-frame pairs with IoU > 0 (gt row, res row, IoU), ordered by gt row then res row.

    Only pairs whose boxes can overlap horizontally are scored (:func:`_candidate_ranges`,
    per class of tracker box widths), in chunks of at most :data:`PAIR_CHUNK` candidates:
    O((G + R) log R + P) for P candidate pairs instead of every same-frame pair.
    """
    empty = np.zeros(0, np.int64)
    if len(gt) == 0 or len(res) == 0:
        return empty, empty, np.zeros(0)
    parts_g, parts_r, parts_iou = [], [], []
    n_frames = len(res_start) - 1
    res_frame_idx = np.repeat(np.arange(n_frames), np.diff(res_start))
    for rows in _width_classes(res):
        sub_start = np.searchsorted(res_frame_idx[rows], np.arange(n_frames + 1), side="left")
        order, lo, hi = _candidate_ranges(gt, res[rows], sub_start, gt_frame_idx)
        order = rows[order]
        reps = hi - lo
        cum = np.cumsum(reps)
        if cum[-1] == 0:
            continue
        cuts = np.searchsorted(cum, np.arange(PAIR_CHUNK, cum[-1], PAIR_CHUNK), side="left")
        bounds = np.unique(np.concatenate([[0], cuts, [len(gt)]]))
        for a, b in pairwise(bounds.tolist()):
            n = reps[a:b]
            pg = np.repeat(np.arange(a, b), n)
            block = np.cumsum(n) - n
            pr = order[np.repeat(lo[a:b] - block, n) + np.arange(len(pg))]
            iou = iou_pairs(gt[pg, 2:6], res[pr, 2:6])
            keep = iou > 0
            parts_g.append(pg[keep])
            parts_r.append(pr[keep])
            parts_iou.append(iou[keep])
    if not parts_g:
        return empty, empty, np.zeros(0)
    pg, pr, iou = np.concatenate(parts_g), np.concatenate(parts_r), np.concatenate(parts_iou)
    sort = np.lexsort((pr, pg))
    return pg[sort], pr[sort], iou[sort]


def align_sequence(
    gt: np.ndarray, res: np.ndarray, *, allow_duplicate_res_ids: bool = False
) -> AlignedSequence:
    """Align ground truth and tracker rows per frame and compute all same-frame IoUs.

    Parameters
    ----------
    gt, res : ndarray, shape (n, >=6), float64
        MOTChallenge rows ``frame, id, left, top, width, height, ...`` (ground truth already
        filtered, see :func:`keep_gt_rows`).
    allow_duplicate_res_ids : bool
        Accept a tracker identity on several boxes of one frame (multi-camera scoring of
        fused global ids); single-sequence scoring rejects it, as TrackEval does.

    Returns
    -------
    AlignedSequence

    Raises
    ------
    SequenceError
        On malformed arrays or an identity appearing twice in one frame.
    """
    gt = _check_rows(gt, "ground truth")
    res = _check_rows(res, "tracker output")
    return align_rows(gt, res, _overlapping_pairs, allow_duplicate_res_ids)


PairFunction = Callable[
    [np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    tuple[np.ndarray, np.ndarray, np.ndarray],
]
"""``(gt, res, gt_start, res_start, gt_frame_idx) -> (pair_gt, pair_res, similarity)``:
every same-frame pair with a positive similarity, ordered by gt row then res row."""


def align_rows(
    gt: np.ndarray, res: np.ndarray, pairs: PairFunction, allow_duplicate_res_ids: bool = False
) -> AlignedSequence:
    """Align rows ``frame, id, …`` per frame and score same-frame pairs with ``pairs``.

    The shared core of :func:`align_sequence` (IoU of boxes) and of the ground-plane
    alignment (a distance similarity); the similarity lands in ``pair_iou``.
    """
    gt = gt[np.argsort(gt[:, 0], kind="stable")]
    res = res[np.argsort(res[:, 0], kind="stable")]
    gt_frames = gt[:, 0].astype(np.int64)
    res_frames = res[:, 0].astype(np.int64)
    gt_id, gt_labels = _relabel(gt[:, 1].astype(np.int64), gt_frames, "ground truth")
    res_id, res_labels = _relabel(
        res[:, 1].astype(np.int64), res_frames, "tracker output", allow_duplicate_res_ids
    )
    frames = np.union1d(gt_frames, res_frames)
    gt_start = np.searchsorted(gt_frames, frames, side="left")
    gt_start = np.append(gt_start, len(gt)).astype(np.int64)
    res_start = np.searchsorted(res_frames, frames, side="left")
    res_start = np.append(res_start, len(res)).astype(np.int64)
    gt_frame_idx = np.searchsorted(frames, gt_frames)
    pair_gt, pair_res, pair_iou = pairs(gt, res, gt_start, res_start, gt_frame_idx)
    pair_counts = np.bincount(gt_frame_idx[pair_gt], minlength=len(frames))
    pair_start = np.concatenate([[0], np.cumsum(pair_counts)]).astype(np.int64)
    return AlignedSequence(
        gt_id=gt_id,
        res_id=res_id,
        gt_labels=gt_labels,
        res_labels=res_labels,
        frames=frames,
        gt_start=gt_start,
        res_start=res_start,
        pair_gt=pair_gt.astype(np.int64),
        pair_res=pair_res.astype(np.int64),
        pair_iou=pair_iou,
        pair_start=pair_start,
    )


def conflict_frames(seq: AlignedSequence, candidate: np.ndarray) -> np.ndarray:
    """Frames where a one-to-one matching of candidate pairs is not trivial.

    A frame is trivial when no ground-truth row and no tracker row has more than one candidate
    pair: then every candidate pair is in the unique maximum-weight matching.

    Parameters
    ----------
    seq : AlignedSequence
    candidate : ndarray, shape (P,), bool
        Pairs with positive matching score.

    Returns
    -------
    ndarray, shape (F,), bool
    """
    per_gt = np.bincount(seq.pair_gt[candidate], minlength=seq.n_gt)
    per_res = np.bincount(seq.pair_res[candidate], minlength=seq.n_res)
    n_frames = len(seq.frames)
    gt_frame = np.repeat(np.arange(n_frames), seq.gt_count())
    res_frame = np.repeat(np.arange(n_frames), seq.res_count())
    bad = np.zeros(n_frames, dtype=bool)
    bad[gt_frame[per_gt > 1]] = True
    bad[res_frame[per_res > 1]] = True
    return bad
