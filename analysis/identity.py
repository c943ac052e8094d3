"""Identity metrics IDF1 / IDP / IDR (Ristani et al. 2016) as TrackEval computes them.

A ground-truth identity g and a tracker identity t "co-occur" in every frame where their boxes
overlap with IoU >= threshold. The one-to-one identity matching maximizes the total number of
co-occurrences (equivalently TrackEval's min-cost formulation, whose cost is
``IDFN + IDFP = n_gt + n_res - 2 IDTP``); then ``IDFN = n_gt - IDTP`` and
``IDFP = n_res - IDTP``.

The matching works on arbitrary integer labels, so the same code scores one camera or the
pooled (camera, frame) co-occurrences of a multi-camera run with global identities.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from analysis.frames import AlignedSequence


@dataclass(frozen=True)
class IdentityCounts:
    """Identity true positives, false positives and false negatives (in detections)."""

    idtp: int = 0
    idfp: int = 0
    idfn: int = 0

    def scores(self) -> dict[str, float]:
        """IDF1, IDP, IDR and the counts (denominators clamped to at least 1, as TrackEval)."""
        tp, fp, fn = self.idtp, self.idfp, self.idfn
        return {
            "IDF1": tp / max(1.0, tp + 0.5 * fp + 0.5 * fn),
            "IDP": tp / max(1.0, tp + fp),
            "IDR": tp / max(1.0, tp + fn),
            "IDTP": tp,
            "IDFP": fp,
            "IDFN": fn,
        }


@dataclass(frozen=True)
class CoOccurrence:
    """Co-occurrence counts of (ground truth, tracker) identity pairs.

    Attributes
    ----------
    gt_label, res_label : ndarray, shape (K,), int64
        Identity labels of each pair.
    count : ndarray, shape (K,), int64
        Number of frames (or camera-frames) in which the pair overlaps enough.
    """

    gt_label: np.ndarray
    res_label: np.ndarray
    count: np.ndarray

    @classmethod
    def concat(cls, parts: list[CoOccurrence]) -> CoOccurrence:
        """Pool several co-occurrence tables (e.g. one per camera), summing repeated pairs."""
        if not parts:
            empty = np.zeros(0, np.int64)
            return cls(empty, empty, empty)
        g = np.concatenate([p.gt_label for p in parts])
        t = np.concatenate([p.res_label for p in parts])
        c = np.concatenate([p.count for p in parts])
        keys, inverse = np.unique(np.stack([g, t], axis=1), axis=0, return_inverse=True)
        summed = np.bincount(inverse.reshape(-1), weights=c, minlength=len(keys))
        return cls(keys[:, 0], keys[:, 1], summed.astype(np.int64))


def co_occurrence(seq: AlignedSequence, threshold: float = 0.5) -> CoOccurrence:
    """Frames in which each (gt identity, tracker identity) pair has IoU >= ``threshold``.

    A pair counts at most once per frame, even when a tracker identity is on several boxes
    of the frame (possible for fused global ids).

    Parameters
    ----------
    seq : AlignedSequence
    threshold : float
        IoU threshold, inclusive (TrackEval's identity metric uses no epsilon).

    Returns
    -------
    CoOccurrence
        With the original identity labels.
    """
    hit = seq.pair_iou >= threshold
    g = seq.gt_id[seq.pair_gt[hit]]
    t = seq.res_id[seq.pair_res[hit]]
    n_t = max(1, seq.n_res_ids)
    pair_key = g * n_t + t
    # a pair co-occurs at most once per frame (matters only for duplicated tracker ids)
    frame_key = np.stack([seq.pair_frame()[hit], pair_key], axis=1)
    pair_key = np.unique(frame_key, axis=0)[:, 1] if len(frame_key) else pair_key
    keys, count = np.unique(pair_key, return_counts=True)
    gi, ti = np.divmod(keys, n_t)
    return CoOccurrence(seq.gt_labels[gi], seq.res_labels[ti], count.astype(np.int64))


def max_identity_matches(co: CoOccurrence) -> int:
    """Total co-occurrence of the best one-to-one identity matching (IDTP).

    Parameters
    ----------
    co : CoOccurrence

    Returns
    -------
    int
    """
    if len(co.count) == 0:
        return 0
    g_labels, gi = np.unique(co.gt_label, return_inverse=True)
    t_labels, ti = np.unique(co.res_label, return_inverse=True)
    weight = np.zeros((len(g_labels), len(t_labels)))
    weight[gi, ti] = co.count
    rows, cols = linear_sum_assignment(weight, maximize=True)
    return int(weight[rows, cols].sum())


def identity_counts(co: CoOccurrence, n_gt: int, n_res: int) -> IdentityCounts:
    """IDTP / IDFP / IDFN from co-occurrences and the numbers of gt and tracker detections."""
    idtp = max_identity_matches(co)
    return IdentityCounts(idtp=idtp, idfp=n_res - idtp, idfn=n_gt - idtp)


def identity_metrics(seq: AlignedSequence, threshold: float = 0.5) -> IdentityCounts:
    """Identity counts of one aligned sequence."""
    return identity_counts(co_occurrence(seq, threshold), seq.n_gt, seq.n_res)
