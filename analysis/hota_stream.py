"""HOTA of a sequence fed in windows of consecutive frames, in two passes.

HOTA's per-frame matching maximises ``alignment * IoU``, where a pair's alignment is a
soft Jaccard index of the two whole trajectories (:mod:`analysis.hota`), so it needs two
passes over the windows:

1. :meth:`HotaStream.first` sums, per (gt, tracker) identity pair, the pair's IoUs
   normalised by their frame's row and column sums, and counts each identity's boxes;
2. :meth:`HotaStream.second` matches each frame with the final alignments and counts, per
   alpha, the true positives of every identity pair; the IoUs of matches are summed exactly
   as NumPy sums the whole array (:class:`analysis.exact_sum.StreamSum`).

Sums over pairs are accumulated in the order of the whole-sequence code (frame, then gt row,
then tracker row), so :meth:`HotaStream.result` equals :func:`analysis.hota.hota_metrics`
exactly. State: a few numbers per identity pair, none per frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from analysis.clear_stream import grow
from analysis.exact_sum import StreamSum
from analysis.frames import AlignedSequence
from analysis.hota import (
    ALPHAS,
    HotaResult,
    empty_hota,
    hota_from_counts,
    hota_matches,
    normalised_similarity,
)
from analysis.iou import EPS

_SHIFT = np.int64(1 << 32)


def _passes(sim: np.ndarray) -> np.ndarray:
    """``sim`` masked by each alpha, shape (19, n): what HOTA's LocA sums."""
    return (sim[np.newaxis, :] >= ALPHAS[:, np.newaxis] - EPS) * sim[np.newaxis, :]


class HotaStream:
    """HOTA sub-metrics of a sequence scored window by window, in two passes.

    Parameters
    ----------
    folder : Path, optional
        Temporary folder for the summed match IoUs.
    """

    def __init__(self, folder: Path | None = None) -> None:
        self._key: dict[int, int] = {}  # gt slot << 32 | res slot -> pair slot
        self.potential = np.zeros(0)
        self.gt_count = np.zeros(0, np.int64)
        self.res_count = np.zeros(0, np.int64)
        self.n_gt = self.n_res = 0
        self.alignment: np.ndarray | None = None
        self.tp = np.zeros(len(ALPHAS))
        self.tpa = np.zeros((len(ALPHAS), 0), np.int64)
        self.loc = StreamSum(folder)

    def _pair_slots(self, seq: AlignedSequence, gt: np.ndarray, res: np.ndarray) -> np.ndarray:
        """Pair slot of each of the window's pairs (new identity pairs get new slots)."""
        keys = gt[seq.pair_gt] * _SHIFT + res[seq.pair_res]
        uniq, inverse = np.unique(keys, return_inverse=True)
        table = self._key
        slots = np.array([table.setdefault(k, len(table)) for k in uniq.tolist()], np.int64)
        return slots[inverse.reshape(-1)] if len(keys) else np.zeros(0, np.int64)

    def first(self, seq: AlignedSequence, gt: np.ndarray, res: np.ndarray) -> None:
        """Pass 1 over one window: alignment sums and per-identity box counts.

        Parameters
        ----------
        seq : AlignedSequence
            The window's alignment.
        gt, res : ndarray, shape (G,) / (R,), int64
            Slot of each ground-truth / tracker row.
        """
        sim_iou = normalised_similarity(seq)
        slots = self._pair_slots(seq, gt, res)
        self.potential = grow(self.potential, len(self._key))
        np.add.at(self.potential, slots, sim_iou)  # in pair order, as one bincount
        self.gt_count = grow(self.gt_count, int(gt.max()) + 1 if len(gt) else 0)
        self.res_count = grow(self.res_count, int(res.max()) + 1 if len(res) else 0)
        self.gt_count[: len(self.gt_count)] += np.bincount(gt, minlength=len(self.gt_count))
        self.res_count[: len(self.res_count)] += np.bincount(res, minlength=len(self.res_count))
        self.n_gt += seq.n_gt
        self.n_res += seq.n_res

    def _pair_ids(self) -> tuple[np.ndarray, np.ndarray]:
        keys = np.fromiter(self._key, np.int64, len(self._key))
        return keys // _SHIFT, keys % _SHIFT

    def finish_first(self) -> bool:
        """End pass 1; False when the result is already known (no gt or no tracker box)."""
        if self.n_gt == 0 or self.n_res == 0:
            return False
        kg, kt = self._pair_ids()
        potential = self.potential[: len(kg)]
        gt_n = self.gt_count[kg].astype(np.float64)
        res_n = self.res_count[kt].astype(np.float64)
        self.alignment = potential / (gt_n + res_n - potential)
        self.tpa = np.zeros((len(ALPHAS), len(kg)), np.int64)
        return True

    def second(self, seq: AlignedSequence, gt: np.ndarray, res: np.ndarray) -> None:
        """Pass 2 over the same window: per-frame matching and true positives per alpha."""
        if self.alignment is None:
            raise RuntimeError("finish_first() must end pass 1 before pass 2")
        slots = self._pair_slots(seq, gt, res)
        m = hota_matches(seq, self.alignment[slots] * seq.pair_iou)
        sim = seq.pair_iou[m]
        passes = sim[np.newaxis, :] >= ALPHAS[:, np.newaxis] - EPS
        self.tp += passes.sum(axis=1)
        n_keys = self.tpa.shape[1]
        flat = (np.arange(len(ALPHAS))[:, np.newaxis] * n_keys + slots[m][np.newaxis, :])[passes]
        self.tpa += np.bincount(flat, minlength=self.tpa.size).reshape(self.tpa.shape)
        self.loc.add(sim)

    def result(self, gt_labels: np.ndarray, res_labels: np.ndarray) -> HotaResult:
        """HOTA sub-metrics of everything added (as :func:`analysis.hota.hota_metrics`).

        Parameters
        ----------
        gt_labels, res_labels : ndarray, int64
            Label of each gt / tracker slot (pairs are summed in label order).
        """
        if self.alignment is None:
            return empty_hota()
        kg, kt = self._pair_ids()
        order = np.lexsort((res_labels[kt], gt_labels[kg]))  # the whole-sequence key order
        # C order, as the whole-sequence array: NumPy then sums each row pairwise, not in
        # sequence (a column-indexed copy may come out in Fortran order)
        tpa = np.ascontiguousarray(self.tpa[:, order], dtype=np.float64)
        gt_n = self.gt_count[kg[order]].astype(np.float64)
        res_n = self.res_count[kt[order]].astype(np.float64)
        loc_sum = self.loc.totals(_passes)
        return hota_from_counts(self.tp, tpa, gt_n, res_n, self.n_gt, self.n_res, loc_sum)

    def close(self) -> None:
        """Remove the temporary file of summed IoUs."""
        self.loc.close()
