"""Tracking metrics of one simulator run, from its ``truth`` and ``tracks`` tables.

Per camera, the local track ids are scored against the camera's ground truth (the figures
of :func:`analysis.evaluate.evaluate_sequence` on what ``mot/<camera>.txt`` holds); across
cameras, the global ids are scored as :func:`analysis.multicam.multicam_identity` does. Each
camera's rows are consumed in windows of frames (:mod:`analysis.camera_stream`), with the
same results as scoring the whole sequence at once. The ``network`` part of
``metrics.json`` comes from :mod:`analysis.communication`, not from here.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.camera_stream import CameraScorer, mot_rows, score_camera
from analysis.frames import SequenceError
from analysis.multicam import MulticamPart, multicam_combine
from analysis.windows import FrameOrderError, WindowSource, frame_windows, table_batches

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
    rows = mot_rows(table, id_column)
    return {cam: rows[idx] for cam, idx in camera_rows(table).items()}


class RunScorer:
    """Per-camera and multi-camera metrics of a run, accumulated one camera at a time.

    Each camera's truth and track rows are consumed in windows of whole consecutive frames
    (:mod:`analysis.camera_stream`): the local, global and final-global scorings share each
    window's alignment, and only per-identity state and counts are kept, so memory is
    bounded by a window, not by the run's length. The figures equal the whole-sequence
    computation exactly.

    Parameters
    ----------
    iou_threshold : float
        Minimum IoU of a match.
    min_visibility : float
        Ground-truth rows with ``visibility < min_visibility`` are not scored.
    final_ids : bool
        Also score ``final_global_id`` across cameras (key ``multicam_final``).
    folder : Path, optional
        Temporary folder for exactly summed match IoUs (the system's by default).
    window_frames : int, optional
        At most this many frames per window of in-memory tables (:meth:`add`); by default
        windows of about :data:`analysis.windows.WINDOW_ROWS` rows.
    """

    def __init__(
        self,
        iou_threshold: float = 0.5,
        min_visibility: float = 0.0,
        final_ids: bool = False,
        folder: Path | None = None,
        window_frames: int | None = None,
    ) -> None:
        self.iou_threshold = iou_threshold
        self.min_visibility = min_visibility
        self.id_columns = ("global_id", "final_global_id") if final_ids else ("global_id",)
        self.folder = folder
        self.window_frames = window_frames
        self.cameras: dict[str, dict] = {}
        self.parts: dict[str, dict[str, MulticamPart]] = {c: {} for c in self.id_columns}

    def add(self, camera: str, truth: pd.DataFrame, tracks: pd.DataFrame) -> None:
        """Score one camera from its in-memory truth and track rows (windows over them)."""
        _require(truth, TRUTH_COLUMNS, "truth")
        _require(tracks, TRACK_COLUMNS + self.id_columns[1:], "tracks")

        def windows() -> Iterator[tuple[pd.DataFrame, pd.DataFrame]]:
            return frame_windows(table_batches(truth), table_batches(tracks), self.window_frames)

        self.add_windows(camera, windows)

    def add_windows(
        self,
        camera: str,
        windows: WindowSource,
        on_window: Callable[[pd.DataFrame, pd.DataFrame], None] | None = None,
    ) -> None:
        """Score one camera from windows of its rows (two passes over ``windows()``).

        Parameters
        ----------
        camera : str
        windows : callable
            Gives a fresh iterator of ``(truth rows, track rows)`` windows of whole,
            consecutive frames (:func:`analysis.windows.frame_windows`).
        on_window : callable, optional
            Called with each window of the first pass (e.g. the agreement figures).

        Raises
        ------
        RunOutputError
            If a column is missing, an identity appears twice in a frame or the rows are
            not in frame order.
        """
        scorer = CameraScorer(self.iou_threshold, self.id_columns, self.min_visibility, self.folder)
        first = True

        def checked(truth: pd.DataFrame, tracks: pd.DataFrame) -> None:
            nonlocal first
            if first:
                _require(truth, TRUTH_COLUMNS, "truth")
                _require(tracks, TRACK_COLUMNS + self.id_columns[1:], "tracks")
                first = False
            if on_window is not None:
                on_window(truth, tracks)

        try:
            score_camera(windows, scorer, checked)
            self.cameras[camera] = scorer.scores()
            for c, part in scorer.parts().items():
                self.parts[c][camera] = part
        except (SequenceError, FrameOrderError) as exc:
            raise RunOutputError(f"camera {camera}: {exc}") from exc
        finally:
            scorer.close()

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
