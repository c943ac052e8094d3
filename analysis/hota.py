"""HOTA (Luiten et al., IJCV 2021) with DetA, AssA and LocA, as TrackEval computes it.

1. Global alignment of every (gt identity, tracker identity) pair: the sum over frames of the
   pair's IoU normalised by the frame's row and column IoU sums, divided by
   ``|g| + |t| - that sum`` (a soft Jaccard index of the two trajectories).
2. Per frame, a Hungarian matching maximizing ``alignment * IoU`` (independent of alpha).
3. For each alpha in 0.05, 0.10, ..., 0.95 the matched pairs with IoU >= alpha are the true
   positives; DetA = TP / (TP + FN + FP), AssA = mean over TPs of the pair's
   ``TPA / (TPA + FNA + FPA)``, LocA = mean IoU of TPs, HOTA = sqrt(DetA * AssA).

The reported HOTA, DetA, AssA and LocA are the means over the 19 alphas. Steps 2 and 3 are
vectorized over frames and alphas; only frames where some row has two or more overlapping
pairs call the Hungarian algorithm.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from analysis.frames import AlignedSequence, conflict_frames
from analysis.iou import EPS

ALPHAS = np.arange(0.05, 0.99, 0.05)
"""The 19 localisation thresholds (the same floating-point values as TrackEval's)."""


@dataclass(frozen=True)
class HotaResult:
    """HOTA sub-metrics per alpha, each an ndarray of shape (19,)."""

    hota: np.ndarray
    det_a: np.ndarray
    ass_a: np.ndarray
    loc_a: np.ndarray
    det_re: np.ndarray
    det_pr: np.ndarray
    ass_re: np.ndarray
    ass_pr: np.ndarray
    tp: np.ndarray

    def scores(self) -> dict[str, float]:
        """Means over alpha of HOTA, DetA, AssA, LocA, DetRe, DetPr, AssRe, AssPr."""
        return {
            "HOTA": float(self.hota.mean()),
            "DetA": float(self.det_a.mean()),
            "AssA": float(self.ass_a.mean()),
            "LocA": float(self.loc_a.mean()),
            "DetRe": float(self.det_re.mean()),
            "DetPr": float(self.det_pr.mean()),
            "AssRe": float(self.ass_re.mean()),
            "AssPr": float(self.ass_pr.mean()),
        }


def normalised_similarity(seq: AlignedSequence) -> np.ndarray:
    """Each pair's IoU over its frame's row sum plus column sum minus itself ``(P,)``:
    HOTA's per-frame share of the pair in the global alignment score (0 where that
    denominator is not above ``EPS``)."""
    sim = seq.pair_iou
    row_sum = np.bincount(seq.pair_gt, weights=sim, minlength=seq.n_gt)
    col_sum = np.bincount(seq.pair_res, weights=sim, minlength=seq.n_res)
    denom = row_sum[seq.pair_gt] + col_sum[seq.pair_res] - sim
    ok = denom > EPS
    sim_iou = np.zeros_like(sim)
    sim_iou[ok] = sim[ok] / denom[ok]
    return sim_iou


def _pair_scores(seq: AlignedSequence) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Matching score per pair, pair-key index, unique keys and per-id detection counts."""
    sim_iou = normalised_similarity(seq)
    n_t = max(1, seq.n_res_ids)
    keys, inverse = np.unique(
        seq.gt_id[seq.pair_gt] * n_t + seq.res_id[seq.pair_res], return_inverse=True
    )
    potential = np.bincount(inverse, weights=sim_iou, minlength=len(keys))
    gt_count = np.bincount(seq.gt_id, minlength=seq.n_gt_ids).astype(np.float64)
    res_count = np.bincount(seq.res_id, minlength=seq.n_res_ids).astype(np.float64)
    kg, kt = np.divmod(keys, n_t)
    alignment = potential / (gt_count[kg] + res_count[kt] - potential)
    return alignment[inverse] * seq.pair_iou, inverse, keys, np.stack([gt_count[kg], res_count[kt]])


def hota_matches(seq: AlignedSequence, score: np.ndarray) -> np.ndarray:
    """Indices of the pairs matched by the per-frame maximum-score assignment.

    Parameters
    ----------
    seq : AlignedSequence
    score : ndarray, shape (P,), float64
        ``alignment * IoU`` per pair.

    Returns
    -------
    ndarray, shape (M,), int64
        Matched pairs with a positive score, by frame then gt row.
    """
    positive = score > 0
    conflict = conflict_frames(seq, positive)
    matched = positive & ~conflict[seq.pair_frame()]
    for k in np.flatnonzero(conflict):
        block, flat = seq.block(int(k), score)
        rows, cols = linear_sum_assignment(-block)
        hit = seq.pairs_at(int(k), flat, rows, cols)
        hit = hit[hit >= 0]
        matched[hit[positive[hit]]] = True
    return np.flatnonzero(matched)


def hota_metrics(seq: AlignedSequence) -> HotaResult:
    """HOTA sub-metrics of one aligned sequence.

    Parameters
    ----------
    seq : AlignedSequence

    Returns
    -------
    HotaResult
    """
    n_alpha = len(ALPHAS)
    if seq.n_gt == 0 or seq.n_res == 0:
        return empty_hota()
    score, inverse, keys, counts = _pair_scores(seq)
    m = hota_matches(seq, score)
    sim = seq.pair_iou[m]
    passes = sim[np.newaxis, :] >= ALPHAS[:, np.newaxis] - EPS
    tp = passes.sum(axis=1).astype(np.float64)
    loc_sum = (passes * sim[np.newaxis, :]).sum(axis=1)
    n_keys = len(keys)
    flat = (np.arange(n_alpha)[:, np.newaxis] * n_keys + inverse[m][np.newaxis, :])[passes]
    tpa = np.bincount(flat, minlength=n_alpha * n_keys).reshape(n_alpha, n_keys).astype(float)
    gt_n, res_n = counts
    return hota_from_counts(tp, tpa, gt_n, res_n, seq.n_gt, seq.n_res, loc_sum)


def empty_hota() -> HotaResult:
    """The HOTA result of a sequence without ground truth or without tracker rows."""
    zeros = np.zeros(len(ALPHAS))
    return HotaResult(zeros, zeros, zeros, np.ones(len(ALPHAS)), zeros, zeros, zeros, zeros, zeros)


def hota_from_counts(
    tp: np.ndarray,
    tpa: np.ndarray,
    gt_n: np.ndarray,
    res_n: np.ndarray,
    n_gt: int,
    n_res: int,
    loc_sum: np.ndarray,
) -> HotaResult:
    """HOTA sub-metrics from the matching's counts.

    Parameters
    ----------
    tp : ndarray, shape (A,)
        True positives per alpha.
    tpa : ndarray, shape (A, K)
        True positives per alpha and (gt, tracker) pair, pairs in key order.
    gt_n, res_n : ndarray, shape (K,)
        Boxes of each pair's gt and tracker identity.
    n_gt, n_res : int
        Ground-truth and tracker rows.
    loc_sum : ndarray, shape (A,)
        Summed IoU of the true positives per alpha.
    """
    denom_tp = np.maximum(1.0, tp)
    ass_a = (tpa * tpa / np.maximum(1.0, gt_n + res_n - tpa)).sum(axis=1) / denom_tp
    ass_re = (tpa * tpa / np.maximum(1.0, gt_n)).sum(axis=1) / denom_tp
    ass_pr = (tpa * tpa / np.maximum(1.0, res_n)).sum(axis=1) / denom_tp
    fn = n_gt - tp
    fp = n_res - tp
    det_re = tp / np.maximum(1.0, tp + fn)
    det_pr = tp / np.maximum(1.0, tp + fp)
    det_a = tp / np.maximum(1.0, tp + fn + fp)
    loc_a = np.maximum(1e-10, loc_sum) / np.maximum(1e-10, tp)
    return HotaResult(
        hota=np.sqrt(det_a * ass_a),
        det_a=det_a,
        ass_a=ass_a,
        loc_a=loc_a,
        det_re=det_re,
        det_pr=det_pr,
        ass_re=ass_re,
        ass_pr=ass_pr,
        tp=tp,
    )
