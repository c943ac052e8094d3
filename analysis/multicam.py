"""Multi-camera identity metrics (Ristani et al. 2016, the DukeMTMC devkit convention).

Every (camera, frame) is one time step of a single multi-camera sequence. Within each camera,
ground truth and tracker boxes "co-occur" when their IoU is >= the threshold; the co-occurrence
counts of (global person id, global tracker id) pairs are summed over cameras, and one global
one-to-one identity matching gives IDTP, hence IDF1 / IDP / IDR. A person tracked under two
different global ids in two cameras therefore loses identity precision and recall here, while
each camera on its own may be perfect.

CLEAR counts (TP, FP, FN, IDSW, Frag, IoU sum) are computed per camera with the global ids
(so IDSW counts changes of a person's global id within a camera) and summed; MOTA, MOTP,
recall and precision are then recomputed from the sums. MT/PT/ML count global persons, not
(camera, person) pairs: a person's coverage is the fraction of all its boxes, over every
camera that saw it, that were matched (so MT + PT + ML = GT_IDs).

Fusion can give two local tracks of one camera the same global id at the same time (label
unions are transitive). Multi-camera scoring accepts that: each such box is still a tracker
box (a false positive unless matched), and a (person, global id) pair co-occurs at most once
per camera-frame.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from analysis.clear import ClearCounts, Coverage, clear_counts_and_coverage
from analysis.frames import AlignedSequence, align_sequence, keep_gt_rows
from analysis.identity import CoOccurrence, co_occurrence, identity_counts

MULTICAM_KEYS: tuple[str, ...] = (
    "IDF1",
    "IDP",
    "IDR",
    "IDTP",
    "IDFP",
    "IDFN",
    "MOTA",
    "MOTP",
    "FP",
    "FN",
    "IDSW",
    "Frag",
    "MT",
    "PT",
    "ML",
    "Recall",
    "Precision",
    "GT_IDs",
    "Dets",
    "GT_Dets",
    "Cameras",
)
"""Keys of :func:`multicam_identity`'s result."""

_EMPTY = np.zeros((0, 10))


def multicam_identity(
    gt_by_cam: dict[str, np.ndarray],
    res_by_cam: dict[str, np.ndarray],
    iou_threshold: float = 0.5,
) -> dict[str, float]:
    """Score a multi-camera run with global identities.

    Parameters
    ----------
    gt_by_cam : dict of str to ndarray, shape (n_c, >=6)
        Per camera, ground-truth MOTChallenge rows whose id column is the global person id
        (rows with ``int(conf) == 0`` are ignored).
    res_by_cam : dict of str to ndarray, shape (m_c, >=6)
        Per camera, tracker rows whose id column is the global track id. A camera missing from
        one of the two dicts is treated as having no rows there.
    iou_threshold : float
        Minimum IoU of a co-occurrence / CLEAR match.

    Returns
    -------
    dict
        The keys of :data:`MULTICAM_KEYS`: identity metrics over (camera, frame) keys, CLEAR
        metrics from counts summed over cameras, ``GT_IDs`` the number of distinct global
        persons, ``Dets`` / ``GT_Dets`` the total numbers of boxes, ``Cameras`` the number of
        cameras.
    """
    cameras = sorted(set(gt_by_cam) | set(res_by_cam))
    seqs = {}
    for cam in cameras:
        gt = keep_gt_rows(np.asarray(gt_by_cam.get(cam, _EMPTY), dtype=np.float64))
        seqs[cam] = align_sequence(gt, res_by_cam.get(cam, _EMPTY), allow_duplicate_res_ids=True)
    return multicam_from_sequences(seqs, iou_threshold)


@dataclass(frozen=True)
class MulticamPart:
    """What one camera contributes to the multi-camera scores (counts only, no rows)."""

    clear: ClearCounts
    coverage: Coverage
    co_occurrence: CoOccurrence
    n_gt: int
    n_res: int


def multicam_part(seq: AlignedSequence, iou_threshold: float = 0.5) -> MulticamPart:
    """One camera's counts: ground truth aligned with tracker rows labelled by global id."""
    counts, cover = clear_counts_and_coverage(seq, iou_threshold)
    return MulticamPart(counts, cover, co_occurrence(seq, iou_threshold), seq.n_gt, seq.n_res)


def multicam_combine(parts: dict[str, MulticamPart]) -> dict[str, float]:
    """The :data:`MULTICAM_KEYS` scores from every camera's :class:`MulticamPart`."""
    cams = sorted(parts)
    clear = ClearCounts()
    for cam in cams:
        clear = clear + parts[cam].clear
    coverage = Coverage.concat([parts[c].coverage for c in cams])
    n_mt, n_pt, n_ml = coverage.mt_pt_ml()
    clear = replace(clear, mt=n_mt, pt=n_pt, ml=n_ml)
    n_gt = sum(parts[c].n_gt for c in cams)
    n_res = sum(parts[c].n_res for c in cams)
    ident = identity_counts(
        CoOccurrence.concat([parts[c].co_occurrence for c in cams]), n_gt, n_res
    )
    out: dict[str, float] = {}
    out.update(ident.scores())
    out.update(clear.scores())
    out.update(
        {"GT_IDs": len(coverage.labels), "Dets": n_res, "GT_Dets": n_gt, "Cameras": len(cams)}
    )
    return {k: out[k] for k in MULTICAM_KEYS}


def multicam_from_sequences(
    seqs: dict[str, AlignedSequence], iou_threshold: float = 0.5
) -> dict[str, float]:
    """:func:`multicam_identity` of cameras already aligned (tracker ids = global ids).

    Parameters
    ----------
    seqs : dict of str to AlignedSequence
        Per camera, ground truth (filtered) aligned with the tracker rows labelled by global
        id (duplicates within a frame allowed).
    iou_threshold : float
        Minimum IoU of a co-occurrence / CLEAR match.
    """
    return multicam_combine({c: multicam_part(seq, iou_threshold) for c, seq in seqs.items()})
