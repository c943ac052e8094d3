"""The ``metrics.json`` of a run, computed with the analysis library's functions.

Sections:

- ``cameras``: per camera, CLEAR MOT / identity / HOTA on local track ids;
- ``multicam``: identity over (camera, frame) keys with each node's *final* labels
  (``final_global_id``: what the network agreed on by the end, the offline convention of
  the DukeMTMC evaluation), plus ``multicam_online`` with the labels as held frame by frame;
- ``fusion``: identity-agreement time and consistent cross-camera pairs
  (:mod:`analysis.agreement`);
- ``ground``: only for runs with moving platforms or ground-frame trackers: CLEAR MOT,
  identity and position RMSE on the ground plane with a 1 m distance threshold, per camera
  and multi-camera (:mod:`analysis.ground_metrics`), and the detections each node dropped
  because their ground position could not be measured;
- ``network``: the network model's summary: communication figures
  (:mod:`analysis.communication`) and the model's own counters.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from functools import partial
from typing import Any

import numpy as np
import pandas as pd

from analysis.windows import (
    WINDOW_ROWS,
    WindowSource,
    frame_windows,
    stream_windows,
    table_batches,
)
from simnet.engine import RunResult
from simnet.logs import TableStore


def clean_json(obj: Any) -> Any:
    """Recursively replace non-finite floats with None so the JSON stays valid."""
    if isinstance(obj, dict):
        return {str(k): clean_json(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [clean_json(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


TRUTH_READ = ["camera", "frame", "time", "person_id", "left", "top", "width", "height"]
TRACKS_READ = [
    "camera",
    "frame",
    "time",
    "track_id",
    "global_id",
    "final_global_id",
    "left",
    "top",
    "width",
    "height",
]


def _camera_windows(tables: Mapping[str, pd.DataFrame]) -> Iterator[tuple[str, WindowSource]]:
    """(camera, windows of its truth and track rows) for every camera in either table, sorted.

    Streamed tables (:class:`~simnet.logs.TableStore`) are read one camera at a time, in
    batches, only the columns the metrics use: a window of frames is in memory, not the
    camera's whole run.
    """
    from analysis.run_metrics import camera_rows

    if isinstance(tables, TableStore):
        cams = set(tables.cameras("truth")) | set(tables.cameras("tracks"))
        for cam in sorted(cams):
            yield cam, partial(_stored_windows, tables, cam)
        return
    truth, tracks = tables["truth"], tables["tracks"]
    t_rows, h_rows = camera_rows(truth), camera_rows(tracks)
    none = np.zeros(0, np.int64)
    for cam in sorted(set(t_rows) | set(h_rows)):
        t = truth.iloc[t_rows.get(cam, none)][TRUTH_READ]
        h = tracks.iloc[h_rows.get(cam, none)][TRACKS_READ]
        yield cam, partial(_memory_windows, t, h)


def _stored_windows(store: TableStore, camera: str) -> Iterator[tuple[pd.DataFrame, pd.DataFrame]]:
    """Windows of one camera's streamed rows (frames must not go backwards in a table)."""
    truth = store.batches("truth", TRUTH_READ, camera, WINDOW_ROWS)
    tracks = store.batches("tracks", TRACKS_READ, camera, WINDOW_ROWS)
    return frame_windows(truth, tracks, rows=WINDOW_ROWS)


def _memory_windows(
    truth: pd.DataFrame, tracks: pd.DataFrame
) -> Iterator[tuple[pd.DataFrame, pd.DataFrame]]:
    """Windows of one camera's in-memory rows (stably sorted by frame first)."""
    return frame_windows(table_batches(truth), table_batches(tracks))


def run_metrics(result: RunResult) -> dict[str, Any]:
    """Every section of ``metrics.json`` (see the module doc), one camera's rows at a time,
    in windows of frames."""
    from analysis.agreement import AgreementStream, agreement_from_cameras, covered_rows
    from analysis.run_metrics import RunScorer

    sc = result.scenario
    scratch = getattr(result.tables, "scratch", None)
    folder = scratch if scratch is not None and scratch.is_dir() else None
    scorer = RunScorer(final_ids=True, folder=folder)
    agreement = []  # per camera (sorted), a few rows per person and label: not per frame
    for cam, windows in _camera_windows(result.tables):
        stream = AgreementStream()

        def covered(truth: pd.DataFrame, tracks: pd.DataFrame, s: AgreementStream = stream) -> None:
            s.add(covered_rows(truth, tracks))

        scorer.add_windows(cam, windows, covered)
        agreement.append(stream.result())
    scored = scorer.result()
    metrics: dict[str, Any] = {
        "cameras": scored["cameras"],
        "multicam": scored["multicam_final"],
        "multicam_online": scored["multicam"],
    }
    metrics["fusion"] = agreement_from_cameras(agreement)
    if "ground" in list(result.tables):  # iterating a TableStore reads nothing
        metrics["ground"] = _ground_section(result)
    metrics["network"] = dict(result.network_summary)
    metrics["policy"] = sc.fusion.policy
    return clean_json(metrics)


def _columns(tables: Any, name: str, columns: list[str]) -> pd.DataFrame:
    """Selected columns of a run table, from memory or from its Parquet file."""
    if hasattr(tables, "read"):
        return tables.read(name, columns)
    return tables[name][columns]


GROUND_READ = {
    "truth": ["frame", "person_id", "x", "y"],
    "ground": ["frame", "track_id", "x", "y"],
    "tracks": ["frame", "track_id", "final_global_id"],
}


def _ground_section(result: RunResult) -> dict[str, Any]:
    """The ``ground`` section: ground-plane metrics and the per-node drop counters.

    Streamed tables are scored one camera at a time, in windows of frames.
    """
    from analysis.ground_metrics import ground_from_windows, ground_metrics

    t = result.tables
    if isinstance(t, TableStore):
        cams = sorted(set(t.cameras("truth")) | set(t.cameras("ground")))

        def windows(cam: str) -> Iterator[tuple[pd.DataFrame, ...]]:
            streams = {n: t.batches(n, c, cam, WINDOW_ROWS) for n, c in GROUND_READ.items()}
            return stream_windows(streams, rows=WINDOW_ROWS)

        folder = t.scratch if t.scratch is not None and t.scratch.is_dir() else None
        out = ground_from_windows(cams, windows, folder=folder)
    else:
        truth = _columns(t, "truth", ["camera", "frame", "person_id", "x", "y"])
        ground = _columns(t, "ground", ["camera", "frame", "track_id", "x", "y"])
        tracks = _columns(t, "tracks", ["camera", "frame", "track_id", "final_global_id"])
        out = ground_metrics(truth, ground, tracks)
    out["dropped"] = result.ground_dropped
    return out
