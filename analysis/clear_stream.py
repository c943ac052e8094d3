"""CLEAR MOT and identity counts of a sequence fed in windows of consecutive frames.

The whole-sequence functions (:func:`analysis.clear.clear_counts_and_coverage`,
:func:`analysis.identity.co_occurrence`) take a sequence's whole alignment; here each window
of frames is aligned on its own (:func:`analysis.frames.align_sequence`) and scored with the
state the next window needs carried over:

- CLEAR: the matches of the last scored frame (the continuity bonus of TrackEval's matching),
  the number of scored frames so far, and per ground-truth identity its last matched tracker
  id and scored-frame step (identity switches, fragmentations), its boxes and its matches
  (MT / PT / ML); the IoUs of matches are summed exactly as NumPy sums the whole array
  (:class:`analysis.exact_sum.StreamSum`);
- identity: the co-occurrence count of every (gt, tracker) identity pair, summed.

Identities are kept in slots numbered in order of first appearance (:class:`LabelSlots`):
per-identity state grows with the number of identities, not with the number of frames. The
results equal the whole-sequence functions' exactly.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from analysis.clear import ClearCounts, Coverage, solve_frame
from analysis.exact_sum import StreamSum
from analysis.frames import AlignedSequence, conflict_frames
from analysis.identity import CoOccurrence, IdentityCounts, co_occurrence, identity_counts
from analysis.iou import EPS


class LabelSlots:
    """A stable slot per identity label, numbered in order of first appearance."""

    def __init__(self) -> None:
        self._slot: dict[int, int] = {}

    def __len__(self) -> int:
        return len(self._slot)

    def slots(self, labels: np.ndarray) -> np.ndarray:
        """Slot of each label, shape (n,), int64 (new labels get new slots)."""
        table = self._slot
        return np.array(
            [table.setdefault(v, len(table)) for v in np.asarray(labels).tolist()], np.int64
        )

    def row_slots(self, labels: np.ndarray, index: np.ndarray) -> np.ndarray:
        """Slot of each row from an alignment's ``labels`` and per-row ``index`` into them."""
        return self.slots(labels)[index] if len(index) else np.zeros(0, np.int64)

    def labels(self) -> np.ndarray:
        """The label of each slot, shape (n_slots,), int64."""
        return np.fromiter(self._slot, np.int64, len(self._slot))


def grow(values: np.ndarray, n: int, fill: float = 0) -> np.ndarray:
    """``values`` extended with ``fill`` to at least ``n`` entries (doubling its capacity)."""
    if len(values) >= n:
        return values
    out = np.full(max(n, 2 * len(values)), fill, values.dtype)
    out[: len(values)] = values
    return out


class ClearStream:
    """CLEAR MOT counts and coverage of a sequence scored window by window.

    Parameters
    ----------
    threshold : float
        Minimum IoU (or similarity) of a match.
    folder : Path, optional
        Temporary folder for the summed match IoUs.
    """

    def __init__(self, threshold: float = 0.5, folder: Path | None = None) -> None:
        self.threshold = threshold
        self.prev: dict[int, int] = {}  # last scored frame: gt slot -> matched res slot
        self.step = 0  # scored frames so far
        self.last_res = np.zeros(0, np.int64)  # per gt slot, -1: never matched
        self.last_step = np.zeros(0, np.int64)
        self.gt_frames = np.zeros(0, np.int64)
        self.tracked = np.zeros(0, np.int64)
        self.n_gt = self.n_res = self.tp = self.idsw = self.runs = 0
        self.iou_sum = StreamSum(folder)

    def _grow(self, n: int) -> None:
        self.last_res = grow(self.last_res, n, -1)
        self.last_step = grow(self.last_step, n, -2)
        self.gt_frames = grow(self.gt_frames, n)
        self.tracked = grow(self.tracked, n)

    def matches(self, seq: AlignedSequence, gt: np.ndarray, res: np.ndarray) -> np.ndarray:
        """Matched pairs of one window (as :func:`analysis.clear.clear_matches`), with the
        previous window's last scored frame as the continuity state of its first frames.

        ``gt`` / ``res`` are the slots of the window's rows, shape (G,) / (R,).
        """
        candidate = seq.pair_iou >= self.threshold - EPS
        conflict = conflict_frames(seq, candidate)
        matched = candidate & ~conflict[seq.pair_frame()]
        scored = np.flatnonzero((seq.gt_count() > 0) & (seq.res_count() > 0))
        for k in np.flatnonzero(conflict).tolist():
            pos = int(np.searchsorted(scored, k))
            prev = self.prev
            if pos > 0:
                prev = self._frame_map(seq, matched, gt, res, int(scored[pos - 1]))
            matched[solve_frame(seq, k, prev, gt, res, self.threshold)] = True
        if len(scored):
            self.prev = self._frame_map(seq, matched, gt, res, int(scored[-1]))
        return np.flatnonzero(matched)

    @staticmethod
    def _frame_map(
        seq: AlignedSequence, matched: np.ndarray, gt: np.ndarray, res: np.ndarray, k: int
    ) -> dict[int, int]:
        block = np.arange(seq.pair_start[k], seq.pair_start[k + 1])
        block = block[matched[block]]
        pairs = zip(gt[seq.pair_gt[block]].tolist(), res[seq.pair_res[block]].tolist(), strict=True)
        return dict(pairs)

    def add(self, seq: AlignedSequence, gt: np.ndarray, res: np.ndarray) -> np.ndarray:
        """Score one window; returns its matched pair indices (into ``seq.pair_*``).

        Parameters
        ----------
        seq : AlignedSequence
            The window's alignment.
        gt, res : ndarray, shape (G,) / (R,), int64
            Slot of each of the window's ground-truth / tracker rows.
        """
        self._grow(int(gt.max()) + 1 if len(gt) else 0)
        self.gt_frames[: len(self.gt_frames)] += np.bincount(gt, minlength=len(self.gt_frames))
        self.n_gt += seq.n_gt
        self.n_res += seq.n_res
        m = self.matches(seq, gt, res)
        mg, mt = gt[seq.pair_gt[m]], res[seq.pair_res[m]]
        scored = (seq.gt_count() > 0) & (seq.res_count() > 0)
        step = self.step + (np.cumsum(scored) - 1)[seq.pair_frame()[m]]
        self.step += int(scored.sum())
        order = np.argsort(mg, kind="stable")
        g, t, s = mg[order], mt[order], step[order]
        first = np.ones(len(g), bool)
        first[1:] = g[1:] != g[:-1]
        prev_t = np.where(first, self.last_res[g], np.roll(t, 1))
        prev_s = np.where(first, self.last_step[g], np.roll(s, 1))
        self.idsw += int(np.count_nonzero((prev_t >= 0) & (prev_t != t)))
        self.runs += int(np.count_nonzero(s != prev_s + 1))
        last = np.ones(len(g), bool)
        last[:-1] = g[1:] != g[:-1]
        self.last_res[g[last]] = t[last]
        self.last_step[g[last]] = s[last]
        self.tracked[: len(self.tracked)] += np.bincount(mg, minlength=len(self.tracked))
        self.tp += len(m)
        self.iou_sum.add(seq.pair_iou[m])
        return m

    def result(self, labels: np.ndarray) -> tuple[ClearCounts, Coverage]:
        """Counts and coverage (identities sorted by label) of everything added.

        Parameters
        ----------
        labels : ndarray, shape (n_slots,), int64
            Ground-truth label of each slot (:meth:`LabelSlots.labels`).
        """
        n = len(labels)
        order = np.argsort(labels, kind="stable")
        gt_frames = self.gt_frames[:n][order] if n else np.zeros(0, np.int64)
        tracked = self.tracked[:n][order] if n else np.zeros(0, np.int64)
        if self.n_res == 0 or self.n_gt == 0:
            cover = Coverage(labels[order], gt_frames, np.zeros_like(gt_frames))
            counts = ClearCounts(fn=self.n_gt, fp=self.n_res, ml=n, trivial=True)
            return counts, cover
        cover = Coverage(labels[order], gt_frames, tracked)
        n_mt, n_pt, n_ml = cover.mt_pt_ml()
        counts = ClearCounts(
            tp=self.tp,
            fn=self.n_gt - self.tp,
            fp=self.n_res - self.tp,
            idsw=self.idsw,
            frag=self.runs - int(np.count_nonzero(tracked)),
            mt=n_mt,
            pt=n_pt,
            ml=n_ml,
            motp_sum=self.iou_sum.total(),
        )
        return counts, cover

    def close(self) -> None:
        """Remove the temporary file of summed IoUs."""
        self.iou_sum.close()


class IdentityStream:
    """Co-occurrence counts of (gt, tracker) identity pairs summed over windows.

    Parameters
    ----------
    threshold : float
        IoU (or similarity) threshold of a co-occurrence, inclusive.
    """

    def __init__(self, threshold: float = 0.5) -> None:
        self.threshold = threshold
        self.co = CoOccurrence.concat([])
        self.n_gt = self.n_res = 0

    def add(self, seq: AlignedSequence) -> None:
        """Count one window's co-occurrences (labels are the window's original ids)."""
        self.co = CoOccurrence.concat([self.co, co_occurrence(seq, self.threshold)])
        self.n_gt += seq.n_gt
        self.n_res += seq.n_res

    def result(self) -> CoOccurrence:
        """The summed counts, pairs sorted by (gt label, tracker label)."""
        return self.co

    def counts(self) -> IdentityCounts:
        """IDTP / IDFP / IDFN of everything added."""
        return identity_counts(self.co, self.n_gt, self.n_res)
