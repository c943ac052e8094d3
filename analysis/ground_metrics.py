"""Tracking metrics on the ground plane: CLEAR MOT and identity with a distance threshold.

The image metrics match a track to a person by box IoU; here they are matched by the
distance between the track's ground position and the person's true position, as the
WILDTRACK and MOTChallenge 3-D evaluations do: a pair is a candidate when the distance is
at most ``threshold`` m (default 1 m), with similarity ``1 - d / threshold``, and the same
CLEAR MOT (:mod:`analysis.clear`) and identity (:mod:`analysis.identity`) matching as the
image metrics runs on that similarity. ``MOTP`` is therefore the mean similarity of
matches; the distance figure is ``RMSE``, the root-mean-square position error of matched
pairs, m.

Per camera the rows are that camera's visible people and its tracks' ground positions;
multi-camera figures pool (camera, frame) keys with global ids, like
:func:`analysis.multicam.multicam_identity`.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from analysis.clear import ClearCounts, clear_counts_and_coverage, clear_matches
from analysis.frames import AlignedSequence, align_rows
from analysis.identity import CoOccurrence, co_occurrence, identity_counts

#: Similarity above which a pair counts as matched: every pair within the distance threshold.
_MIN_SIM = 1e-9


def align_ground(
    gt: np.ndarray, res: np.ndarray, threshold: float = 1.0, allow_duplicate_res_ids: bool = False
) -> AlignedSequence:
    """Align ground-plane rows per frame with a distance similarity.

    Parameters
    ----------
    gt, res : ndarray, shape (n, 4)
        Rows ``frame, id, x, y`` (m).
    threshold : float
        Largest matching distance, m.
    allow_duplicate_res_ids : bool
        Accept a tracker id twice in a frame (pooled multi-camera keys).

    Returns
    -------
    AlignedSequence
        With ``pair_iou`` holding the similarity ``1 - d / threshold`` (> 0).
    """
    gt = np.asarray(gt, np.float64).reshape(-1, 4)
    res = np.asarray(res, np.float64).reshape(-1, 4)

    def pairs(
        g: np.ndarray, r: np.ndarray, _gs: np.ndarray, res_start: np.ndarray, gt_frame: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        pg, pr = _same_frame_pairs(gt_frame, np.diff(res_start), res_start[:-1])
        sim = 1.0 - np.hypot(g[pg, 2] - r[pr, 2], g[pg, 3] - r[pr, 3]) / threshold
        keep = sim > 0
        return pg[keep], pr[keep], sim[keep]

    return align_rows(gt, res, pairs, allow_duplicate_res_ids)


def _same_frame_pairs(
    gt_frame: np.ndarray, res_count: np.ndarray, res_first: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Every same-frame (gt row, res row) pair, by gt row then res row.

    ``gt_frame (G,)`` is each gt row's frame index, ``res_count`` / ``res_first (F,)`` the
    tracker rows per frame and the first of them.
    """
    reps = res_count[gt_frame]
    pair_gt = np.repeat(np.arange(len(gt_frame)), reps)
    start = np.cumsum(reps) - reps
    offset = np.arange(len(pair_gt)) - np.repeat(start, reps)
    return pair_gt, np.repeat(res_first[gt_frame], reps) + offset


def _rmse(seq: AlignedSequence, threshold: float) -> tuple[float, int]:
    """Sum of squared errors and number of CLEAR-matched pairs."""
    m = clear_matches(seq, _MIN_SIM)
    d = threshold * (1.0 - seq.pair_iou[m])
    return float((d**2).sum()), len(m)


def ground_sequence_metrics(
    gt: np.ndarray, res: np.ndarray, threshold: float = 1.0
) -> dict[str, float]:
    """CLEAR MOT, identity and RMSE of one camera's ground rows (see :func:`align_ground`)."""
    seq = align_ground(gt, res, threshold)
    clear, cover = clear_counts_and_coverage(seq, _MIN_SIM)
    n_mt, n_pt, n_ml = cover.mt_pt_ml()
    clear = replace(clear, mt=n_mt, pt=n_pt, ml=n_ml)
    ident = identity_counts(co_occurrence(seq, _MIN_SIM), seq.n_gt, seq.n_res)
    sse, n = _rmse(seq, threshold)
    return {**ident.scores(), **clear.scores(), "RMSE": np.sqrt(sse / n) if n else np.nan}


def _rows(table: pd.DataFrame, id_column: str) -> dict[str, np.ndarray]:
    out = {}
    for cam, g in table.groupby("camera", sort=True):
        out[str(cam)] = g[["frame", id_column, "x", "y"]].to_numpy(np.float64)
    return out


def ground_metrics(
    truth: pd.DataFrame,
    ground: pd.DataFrame,
    tracks: pd.DataFrame,
    threshold: float = 1.0,
    id_column: str = "final_global_id",
) -> dict[str, object]:
    """The ``ground`` section of ``metrics.json``.

    Parameters
    ----------
    truth : DataFrame
        ``camera, frame, person_id, x, y`` of the people each camera sees.
    ground : DataFrame
        ``camera, frame, track_id, x, y``: reported tracks' ground positions.
    tracks : DataFrame
        ``camera, frame, track_id`` and ``id_column`` (global ids for multi-camera scores).
    threshold : float
        Matching distance, m.
    id_column : str
        Global id column of ``tracks`` for the multi-camera figures.

    Returns
    -------
    dict
        ``threshold_m``, ``cameras`` (per camera metrics), ``multicam`` (pooled identity and
        CLEAR over (camera, frame) keys with global ids, RMSE).
    """
    gt = _rows(truth, "person_id")
    local = _rows(ground, "track_id")
    keyed = ground.merge(
        tracks[["camera", "frame", "track_id", id_column]],
        on=["camera", "frame", "track_id"],
        how="left",
    )
    glob = _rows(keyed, id_column)
    empty = np.zeros((0, 4))
    cams = sorted(set(gt) | set(local))
    per_cam = {
        c: ground_sequence_metrics(gt.get(c, empty), local.get(c, empty), threshold) for c in cams
    }
    clear, parts, sse, n, n_gt, n_res = ClearCounts(), [], 0.0, 0, 0, 0
    for c in cams:
        seq = align_ground(gt.get(c, empty), glob.get(c, empty), threshold, True)
        counts, _ = clear_counts_and_coverage(seq, _MIN_SIM)
        clear = clear + counts
        parts.append(co_occurrence(seq, _MIN_SIM))
        s, k = _rmse(seq, threshold)
        sse, n, n_gt, n_res = sse + s, n + k, n_gt + seq.n_gt, n_res + seq.n_res
    ident = identity_counts(CoOccurrence.concat(parts), n_gt, n_res)
    scores = clear.scores()
    multicam = {
        **ident.scores(),
        **{k: scores[k] for k in ("MOTA", "MOTP", "IDSW", "FP", "FN", "Recall", "Precision")},
        "RMSE": np.sqrt(sse / n) if n else np.nan,
        "Cameras": len(cams),
    }
    return {"threshold_m": threshold, "cameras": per_cam, "multicam": multicam}
