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

from collections.abc import Callable, Iterator
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.clear import ClearCounts, clear_counts_and_coverage, clear_matches
from analysis.clear_stream import ClearStream, IdentityStream, LabelSlots
from analysis.exact_sum import StreamSum
from analysis.frames import AlignedSequence, align_rows
from analysis.identity import CoOccurrence, co_occurrence, identity_counts
from analysis.windows import stream_windows, table_batches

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


def _camera_groups(table: pd.DataFrame, columns: list[str]) -> dict[str, pd.DataFrame]:
    """Per camera (sorted), ``columns`` of its rows in table order."""
    return {str(c): g[columns] for c, g in table.groupby("camera", sort=True, observed=True)}


GroundWindows = Callable[[str], Iterator[tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]]]
"""Camera name to a fresh iterator of windows of its (truth, ground, tracks) rows: whole,
consecutive frames (:func:`analysis.windows.stream_windows`)."""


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
    gt = _camera_groups(truth, ["frame", "person_id", "x", "y"])
    local = _camera_groups(ground, ["frame", "track_id", "x", "y"])
    keys = _camera_groups(tracks, ["frame", "track_id", id_column])
    cams = sorted(set(gt) | set(local))
    empty = {
        "truth": truth[["frame", "person_id", "x", "y"]].iloc[:0],
        "ground": ground[["frame", "track_id", "x", "y"]].iloc[:0],
        "tracks": tracks[["frame", "track_id", id_column]].iloc[:0],
    }

    def windows(cam: str) -> Iterator[tuple[pd.DataFrame, ...]]:
        streams = {
            name: table_batches(rows.get(cam, empty[name]))
            for name, rows in (("truth", gt), ("ground", local), ("tracks", keys))
        }
        return stream_windows(streams)

    return ground_from_windows(cams, windows, threshold, id_column)


def ground_from_windows(
    cameras: list[str],
    windows: GroundWindows,
    threshold: float = 1.0,
    id_column: str = "final_global_id",
    folder: Path | None = None,
) -> dict[str, object]:
    """:func:`ground_metrics` from each camera's windows of rows (memory: a window).

    Parameters
    ----------
    cameras : list of str
        Cameras in the truth or ground tables, sorted.
    windows : callable
        Per camera, windows of its truth (``frame, person_id, x, y``), ground
        (``frame, track_id, x, y``) and track (``frame, track_id, id_column``) rows.
    threshold, id_column
        As for :func:`ground_metrics`.
    folder : Path, optional
        Temporary folder for exactly summed values.
    """
    per_cam: dict[str, dict[str, float]] = {}
    clear, parts, sse, n, n_gt, n_res = ClearCounts(), [], 0.0, 0, 0, 0
    for cam in cameras:
        stream = GroundStream(threshold, id_column, folder)
        try:
            for truth, ground, tracks in windows(cam):
                stream.add(truth, ground, tracks)
            per_cam[cam] = stream.local.metrics(stream.gt_slots.labels())
            counts, _ = stream.glob.clear.result(stream.gt_slots.labels())
            clear = clear + counts
            parts.append(stream.glob.identity.result())
            sse, n = sse + stream.glob.sse.total(), n + stream.glob.clear.tp
            n_gt, n_res = n_gt + stream.glob.clear.n_gt, n_res + stream.glob.clear.n_res
        finally:
            stream.close()
    ident = identity_counts(CoOccurrence.concat(parts), n_gt, n_res)
    scores = clear.scores()
    multicam = {
        **ident.scores(),
        **{k: scores[k] for k in ("MOTA", "MOTP", "IDSW", "FP", "FN", "Recall", "Precision")},
        "RMSE": np.sqrt(sse / n) if n else np.nan,
        "Cameras": len(cameras),
    }
    return {"threshold_m": threshold, "cameras": per_cam, "multicam": multicam}


class _GroundScores:
    """CLEAR, identity and squared errors of one labelling of a camera's ground rows."""

    def __init__(self, threshold: float, folder: Path | None) -> None:
        self.threshold = threshold
        self.slots = LabelSlots()
        self.clear = ClearStream(_MIN_SIM, folder)
        self.identity = IdentityStream(_MIN_SIM)
        self.sse = StreamSum(folder)

    def add(self, seq: AlignedSequence, gt: np.ndarray) -> None:
        m = self.clear.add(seq, gt, self.slots.row_slots(seq.res_labels, seq.res_id))
        self.identity.add(seq)
        d = self.threshold * (1.0 - seq.pair_iou[m])
        self.sse.add(d**2)

    def metrics(self, gt_labels: np.ndarray) -> dict[str, float]:
        """:func:`ground_sequence_metrics` of everything added."""
        clear, _ = self.clear.result(gt_labels)
        n = self.clear.tp
        rmse = np.sqrt(self.sse.total() / n) if n else np.nan
        return {**self.identity.counts().scores(), **clear.scores(), "RMSE": rmse}

    def close(self) -> None:
        self.clear.close()
        self.sse.close()


class GroundStream:
    """One camera's ground-plane scores, fed in windows of frames.

    Parameters
    ----------
    threshold : float
        Matching distance, m.
    id_column : str
        Global id column of the track rows (multi-camera figures).
    folder : Path, optional
        Temporary folder for exactly summed values.
    """

    def __init__(self, threshold: float, id_column: str, folder: Path | None = None) -> None:
        self.threshold = threshold
        self.id_column = id_column
        self.gt_slots = LabelSlots()
        self.local = _GroundScores(threshold, folder)
        self.glob = _GroundScores(threshold, folder)

    def add(self, truth: pd.DataFrame, ground: pd.DataFrame, tracks: pd.DataFrame) -> None:
        """Score one window of the camera's truth, ground and track rows."""
        gt = truth[["frame", "person_id", "x", "y"]].to_numpy(np.float64)
        res = ground[["frame", "track_id", "x", "y"]].to_numpy(np.float64)
        seq = align_ground(gt, res, self.threshold)
        gt_slots = self.gt_slots.row_slots(seq.gt_labels, seq.gt_id)
        self.local.add(seq, gt_slots)
        keyed = ground.merge(
            tracks[["frame", "track_id", self.id_column]], on=["frame", "track_id"], how="left"
        )
        glob = keyed[["frame", self.id_column, "x", "y"]].to_numpy(np.float64)
        self.glob.add(align_ground(gt, glob, self.threshold, True), gt_slots)

    def close(self) -> None:
        """Remove the temporary files."""
        self.local.close()
        self.glob.close()
