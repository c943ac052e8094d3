"""One call to score a tracker on one sequence with every metric family (CLEAR, identity, HOTA).

The same-frame IoUs are computed once (:func:`analysis.frames.align_sequence`) and shared by
the three families. Ground truth follows the MOT15 convention of TrackEval: rows whose ``conf``
column truncates to 0 are dropped; there is no class or distractor filtering.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from analysis.clear import ClearCounts, clear_counts
from analysis.frames import AlignedSequence, align_sequence, keep_gt_rows
from analysis.hota import HotaResult, hota_metrics
from analysis.identity import IdentityCounts, identity_metrics

METRIC_KEYS: tuple[str, ...] = (
    "MOTA",
    "MOTP",
    "IDF1",
    "IDP",
    "IDR",
    "IDTP",
    "IDFP",
    "IDFN",
    "FP",
    "FN",
    "IDSW",
    "Frag",
    "MT",
    "PT",
    "ML",
    "Recall",
    "Precision",
    "HOTA",
    "DetA",
    "AssA",
    "LocA",
    "GT_IDs",
    "Dets",
    "GT_Dets",
)
"""Keys of :func:`evaluate_sequence`'s result, in display order."""

COUNT_KEYS = frozenset(
    {
        "IDTP",
        "IDFP",
        "IDFN",
        "FP",
        "FN",
        "IDSW",
        "Frag",
        "MT",
        "PT",
        "ML",
        "GT_IDs",
        "Dets",
        "GT_Dets",
    }
)
"""Keys whose values are integer counts."""


@dataclass(frozen=True)
class SequenceScore:
    """Raw results of one sequence, from which scores and combinations are computed."""

    clear: ClearCounts
    identity: IdentityCounts
    hota: HotaResult
    gt_ids: int
    dets: int
    gt_dets: int

    def scores(self) -> dict[str, float]:
        """The :data:`METRIC_KEYS` dictionary."""
        out: dict[str, float] = {}
        out.update(self.clear.scores())
        out.update(self.identity.scores())
        hota = self.hota.scores()
        out.update({k: hota[k] for k in ("HOTA", "DetA", "AssA", "LocA")})
        out.update({"GT_IDs": self.gt_ids, "Dets": self.dets, "GT_Dets": self.gt_dets})
        return {k: out[k] for k in METRIC_KEYS}


def score_aligned(seq: AlignedSequence, iou_threshold: float = 0.5) -> SequenceScore:
    """Raw CLEAR, identity and HOTA results of an aligned sequence."""
    return SequenceScore(
        clear=clear_counts(seq, iou_threshold),
        identity=identity_metrics(seq, iou_threshold),
        hota=hota_metrics(seq),
        gt_ids=seq.n_gt_ids,
        dets=seq.n_res,
        gt_dets=seq.n_gt,
    )


def evaluate_aligned(seq: AlignedSequence, iou_threshold: float = 0.5) -> dict[str, float]:
    """All metrics of an already aligned sequence (see :func:`evaluate_sequence`)."""
    return score_aligned(seq, iou_threshold).scores()


def score_sequence(gt: np.ndarray, res: np.ndarray, iou_threshold: float = 0.5) -> SequenceScore:
    """Raw results of one sequence (same inputs as :func:`evaluate_sequence`)."""
    return score_aligned(align_sequence(keep_gt_rows(gt), res), iou_threshold)


def combine_scores(parts: list[SequenceScore]) -> dict[str, float]:
    """Scores of several sequences together, as TrackEval's ``COMBINED_SEQ`` row.

    CLEAR and identity counts are summed and the ratios recomputed; for HOTA, per alpha the
    TP / FN / FP are summed, AssA is the TP-weighted mean of the sequences' AssA and LocA the
    TP-weighted mean LocA; then the means over alpha are taken. Identity counts ``GT_IDs``,
    ``Dets`` and ``GT_Dets`` are summed.
    """
    clear = sum((p.clear for p in parts), ClearCounts())
    ident = IdentityCounts(
        sum(p.identity.idtp for p in parts),
        sum(p.identity.idfp for p in parts),
        sum(p.identity.idfn for p in parts),
    )
    tp = sum((p.hota.tp for p in parts), np.zeros_like(parts[0].hota.tp)) if parts else None
    out: dict[str, float] = {}
    out.update(clear.scores())
    out.update(ident.scores())
    if parts:
        out.update(_combine_hota(parts, tp))
    else:
        out.update({"HOTA": 0.0, "DetA": 0.0, "AssA": 0.0, "LocA": 1.0})
    out.update(
        {
            "GT_IDs": sum(p.gt_ids for p in parts),
            "Dets": sum(p.dets for p in parts),
            "GT_Dets": sum(p.gt_dets for p in parts),
        }
    )
    return {k: out[k] for k in METRIC_KEYS}


def _combine_hota(parts: list[SequenceScore], tp: np.ndarray) -> dict[str, float]:
    fn = sum(p.gt_dets - p.hota.tp for p in parts)
    fp = sum(p.dets - p.hota.tp for p in parts)
    ass_a = sum(p.hota.ass_a * p.hota.tp for p in parts) / np.maximum(1.0, tp)
    loc_w = sum(p.hota.loc_a * p.hota.tp for p in parts)
    loc_a = np.maximum(1e-10, loc_w) / np.maximum(1e-10, tp)
    det_a = tp / np.maximum(1.0, tp + fn + fp)
    hota = np.sqrt(det_a * ass_a)
    return {
        "HOTA": float(hota.mean()),
        "DetA": float(det_a.mean()),
        "AssA": float(ass_a.mean()),
        "LocA": float(loc_a.mean()),
    }


def evaluate_sequence(
    gt: np.ndarray, res: np.ndarray, iou_threshold: float = 0.5
) -> dict[str, float]:
    """Score tracker output against ground truth on one sequence.

    Parameters
    ----------
    gt : ndarray, shape (n, >=6), float64
        Ground-truth MOTChallenge rows ``frame, id, left, top, width, height[, conf, ...]``
        (boxes in pixels). Rows with ``int(conf) == 0`` are ignored.
    res : ndarray, shape (m, >=6), float64
        Tracker rows in the same format (``conf`` is not used).
    iou_threshold : float
        Minimum IoU of a match for CLEAR and identity metrics (HOTA always averages over
        alpha = 0.05 ... 0.95).

    Returns
    -------
    dict
        Exactly the keys of :data:`METRIC_KEYS`: rates as float in [0, 1] (MOTA may be
        negative), counts (see :data:`COUNT_KEYS`) as int. ``Dets`` / ``GT_Dets`` are the
        numbers of tracker / ground-truth boxes, ``GT_IDs`` the number of ground-truth
        identities.

    Raises
    ------
    analysis.frames.SequenceError
        If an array is malformed or an identity appears twice in one frame.
    """
    return score_sequence(gt, res, iou_threshold).scores()
