"""Tracking metrics of one simulator run, from its ``truth`` and ``tracks`` tables.

Per camera, the local track ids are scored against the camera's ground truth with
:func:`analysis.evaluate.evaluate_sequence` (what ``mot/<camera>.txt`` holds); across cameras,
the global ids are scored with :func:`analysis.multicam.multicam_identity`. The ``network``
part of ``metrics.json`` comes from :mod:`analysis.communication`, not from here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from analysis.evaluate import evaluate_sequence
from analysis.frames import SequenceError
from analysis.multicam import multicam_identity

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


def rows_by_camera(table: pd.DataFrame, id_column: str) -> dict[str, np.ndarray]:
    """Per camera, (n, 10) MOTChallenge rows of ``table`` with ids from ``id_column``."""
    return {
        str(cam): _mot_rows(part, id_column) for cam, part in table.groupby("camera", sort=True)
    }


def metrics_from_tables(
    truth: pd.DataFrame,
    tracks: pd.DataFrame,
    *,
    iou_threshold: float = 0.5,
    min_visibility: float = 0.0,
) -> dict[str, dict]:
    """Per-camera and multi-camera metrics from in-memory run tables.

    Parameters
    ----------
    truth : pandas.DataFrame
        Columns ``camera, frame, person_id, left, top, width, height`` (and optionally
        ``visibility`` in 0..1), one row per (camera, frame, visible person); boxes in pixels.
    tracks : pandas.DataFrame
        Columns ``camera, frame, track_id, global_id, left, top, width, height``.
    iou_threshold : float
        Minimum IoU of a match.
    min_visibility : float
        Ground-truth rows with ``visibility < min_visibility`` are not scored (0 keeps all,
        as MOTChallenge scores occluded people).

    Returns
    -------
    dict
        ``{"cameras": {camera: evaluate_sequence(...)}, "multicam": multicam_identity(...)}``;
        cameras are those appearing in either table, sorted.

    Raises
    ------
    RunOutputError
        If a required column is missing.
    """
    _require(truth, TRUTH_COLUMNS, "truth")
    _require(tracks, TRACK_COLUMNS, "tracks")
    if "visibility" in truth.columns and min_visibility > 0:
        truth = truth[truth["visibility"].to_numpy() >= min_visibility]
    gt_by_cam = rows_by_camera(truth, "person_id")
    local = rows_by_camera(tracks, "track_id")
    global_ = rows_by_camera(tracks, "global_id")
    empty = np.zeros((0, 10))
    cameras = sorted(set(gt_by_cam) | set(local))
    per_camera = {}
    for cam in cameras:
        try:
            per_camera[cam] = evaluate_sequence(
                gt_by_cam.get(cam, empty), local.get(cam, empty), iou_threshold
            )
        except SequenceError as exc:
            raise RunOutputError(f"camera {cam}: {exc}") from exc
    try:
        multicam = multicam_identity(gt_by_cam, global_, iou_threshold)
    except SequenceError as exc:
        raise RunOutputError(f"global ids: {exc}") from exc
    return {"cameras": per_camera, "multicam": multicam}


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
