"""Tracking metrics of one simulator run, from its ``truth`` and ``tracks`` tables.

Per camera, the local track ids are scored against the camera's ground truth with
:func:`analysis.evaluate.evaluate_sequence` (what ``mot/<camera>.txt`` holds); across cameras,
the global ids are scored with :func:`analysis.multicam.multicam_identity`. The ``network``
part of ``metrics.json`` comes from :mod:`analysis.communication`, not from here.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.evaluate import evaluate_aligned
from analysis.frames import AlignedSequence, SequenceError, align_sequence, keep_gt_rows
from analysis.multicam import MulticamPart, multicam_combine, multicam_part

TRUTH_COLUMNS = ("camera", "frame", "person_id", "left", "top", "width", "height")
TRACK_COLUMNS = ("camera", "frame", "track_id", "global_id", "left", "top", "width", "height")


class RunOutputError(ValueError):
    """A run folder or table that cannot be scored (missing file or column)."""

    def __init__(self, message: str, file: str | Path | None = None) -> None:
        self.file = None if file is None else str(file)
        prefix = "" if file is None else f"{Path(file).name}: "
        super().__init__(prefix + message)


def _require(table: pd.DataFrame, columns: tuple[str, ...], name: str) -> None:
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise RunOutputError(f"missing column(s) {', '.join(missing)}", name)


def _mot_rows(table: pd.DataFrame, id_column: str) -> np.ndarray:
    """(n, 10) MOTChallenge rows ``frame, id, left, top, width, height, 1, -1, -1, -1``."""
    out = np.full((len(table), 10), -1.0)
    out[:, 0] = table["frame"].to_numpy(np.float64)
    out[:, 1] = table[id_column].to_numpy(np.float64)
    out[:, 2:6] = table[["left", "top", "width", "height"]].to_numpy(np.float64)
    out[:, 6] = 1.0
    return out


def camera_rows(table: pd.DataFrame) -> dict[str, np.ndarray]:
    """Per camera (sorted), the row positions of ``table`` in table order, shape (n_c,)."""
    if len(table) == 0:
        return {}
    codes, names = pd.factorize(table["camera"], sort=True)
    order = np.argsort(codes, kind="stable")
    bounds = np.searchsorted(codes[order], np.arange(len(names) + 1))
    return {str(names[k]): order[bounds[k] : bounds[k + 1]] for k in range(len(names))}


def rows_by_camera(table: pd.DataFrame, id_column: str) -> dict[str, np.ndarray]:
    """Per camera, (n, 10) MOTChallenge rows of ``table`` with ids from ``id_column``."""
    rows = _mot_rows(table, id_column)
    return {cam: rows[idx] for cam, idx in camera_rows(table).items()}


def with_res_ids(seq: AlignedSequence, res_rows: np.ndarray, ids: np.ndarray) -> AlignedSequence:
    """``seq`` with its tracker rows relabelled: the alignment of the same boxes, other ids.

    Parameters
    ----------
    seq : AlignedSequence
        Aligned from tracker rows ``res_rows`` (MOTChallenge, in their original order).
    res_rows : ndarray, shape (m, >=6)
    ids : ndarray, shape (m,), int64
        New identity of each of ``res_rows`` (duplicates within a frame allowed).
    """
    order = np.argsort(np.asarray(res_rows, np.float64)[:, 0], kind="stable")
    labels, index = np.unique(
        np.asarray(ids, np.float64).astype(np.int64)[order], return_inverse=True
    )
    return replace(seq, res_id=index.astype(np.int64), res_labels=labels)


class RunScorer:
    """Per-camera and multi-camera metrics of a run, accumulated one camera at a time.

    Each camera's truth and track boxes are aligned once (same-frame IoUs); the local,
    global and final-global scorings share that alignment, and only counts are kept
    between cameras, so memory is bounded by one camera's rows.

    Parameters
    ----------
    iou_threshold : float
        Minimum IoU of a match.
    min_visibility : float
        Ground-truth rows with ``visibility < min_visibility`` are not scored.
    final_ids : bool
        Also score ``final_global_id`` across cameras (key ``multicam_final``).
    """

    def __init__(
        self, iou_threshold: float = 0.5, min_visibility: float = 0.0, final_ids: bool = False
    ) -> None:
        self.iou_threshold = iou_threshold
        self.min_visibility = min_visibility
        self.id_columns = ("global_id", "final_global_id") if final_ids else ("global_id",)
        self.cameras: dict[str, dict] = {}
        self.parts: dict[str, dict[str, MulticamPart]] = {c: {} for c in self.id_columns}

    def add(self, camera: str, truth: pd.DataFrame, tracks: pd.DataFrame) -> None:
        """Score one camera from its truth and track rows (table order)."""
        _require(truth, TRUTH_COLUMNS, "truth")
        _require(tracks, TRACK_COLUMNS + self.id_columns[1:], "tracks")
        if "visibility" in truth.columns and self.min_visibility > 0:
            truth = truth[truth["visibility"].to_numpy() >= self.min_visibility]
        res = _mot_rows(tracks, "track_id")
        try:
            seq = align_sequence(keep_gt_rows(_mot_rows(truth, "person_id")), res)
        except SequenceError as exc:
            raise RunOutputError(f"camera {camera}: {exc}") from exc
        self.cameras[camera] = evaluate_aligned(seq, self.iou_threshold)
        for c in self.id_columns:
            relabelled = with_res_ids(seq, res, tracks[c].to_numpy(np.int64))
            self.parts[c][camera] = multicam_part(relabelled, self.iou_threshold)

    def result(self) -> dict[str, dict]:
        """``cameras`` (sorted), ``multicam`` and, with final ids, ``multicam_final``."""
        out: dict[str, dict] = {"cameras": {c: self.cameras[c] for c in sorted(self.cameras)}}
        out["multicam"] = multicam_combine(self.parts["global_id"])
        if "final_global_id" in self.parts:
            out["multicam_final"] = multicam_combine(self.parts["final_global_id"])
        return out


def metrics_from_tables(
    truth: pd.DataFrame,
    tracks: pd.DataFrame,
    *,
    iou_threshold: float = 0.5,
    min_visibility: float = 0.0,
    final_ids: bool = False,
) -> dict[str, dict]:
    """Per-camera and multi-camera metrics from in-memory run tables.

    Parameters
    ----------
    truth : pandas.DataFrame
        Columns ``camera, frame, person_id, left, top, width, height`` (and optionally
        ``visibility`` in 0..1), one row per (camera, frame, visible person); boxes in pixels.
    tracks : pandas.DataFrame
        Columns ``camera, frame, track_id, global_id, left, top, width, height`` (and
        ``final_global_id`` with ``final_ids``).
    iou_threshold : float
        Minimum IoU of a match.
    min_visibility : float
        Ground-truth rows with ``visibility < min_visibility`` are not scored (0 keeps all,
        as MOTChallenge scores occluded people).
    final_ids : bool
        Also score ``final_global_id`` across cameras (key ``multicam_final``).

    Returns
    -------
    dict
        ``{"cameras": {camera: evaluate_sequence(...)}, "multicam": multicam_identity(...)}``
        (and ``multicam_final``); cameras are those appearing in either table, sorted.

    Raises
    ------
    RunOutputError
        If a required column is missing.
    """
    _require(truth, TRUTH_COLUMNS, "truth")
    _require(tracks, TRACK_COLUMNS + (("final_global_id",) if final_ids else ()), "tracks")
    if "visibility" in truth.columns and min_visibility > 0:
        truth = truth[truth["visibility"].to_numpy() >= min_visibility]
    scorer = RunScorer(iou_threshold, min_visibility, final_ids)
    t_rows, h_rows = camera_rows(truth), camera_rows(tracks)
    none = np.zeros(0, np.int64)
    for cam in sorted(set(t_rows) | set(h_rows)):
        scorer.add(cam, truth.iloc[t_rows.get(cam, none)], tracks.iloc[h_rows.get(cam, none)])
    return scorer.result()


def compute_run_metrics(run_dir: str | Path, **kwargs: float) -> dict[str, dict]:
    """Per-camera and multi-camera metrics of a run folder.

    Parameters
    ----------
    run_dir : str or Path
        Folder holding ``truth.parquet`` and ``tracks.parquet``.
    **kwargs
        Passed to :func:`metrics_from_tables` (``iou_threshold``, ``min_visibility``).

    Returns
    -------
    dict
        See :func:`metrics_from_tables`.

    Raises
    ------
    RunOutputError
        If a table is missing, unreadable or lacks a column.
    """
    run_dir = Path(run_dir)
    tables = {}
    for name in ("truth", "tracks"):
        path = run_dir / f"{name}.parquet"
        if not path.is_file():
            raise RunOutputError("file not found", path)
        try:
            tables[name] = pd.read_parquet(path)
        except Exception as exc:  # pyarrow raises several unrelated types
            raise RunOutputError(f"cannot read parquet table ({exc})", path) from exc
    return metrics_from_tables(tables["truth"], tables["tracks"], **kwargs)
