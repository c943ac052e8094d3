"""Append-only columnar logs that become the run's tables."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd


class ColumnLog:
    """Rows appended in blocks of numpy arrays, turned into one DataFrame at the end.

    Parameters
    ----------
    columns : dict
        Column name → numpy dtype (``object`` for strings). Fixes column order and types.
    """

    def __init__(self, columns: dict[str, Any]) -> None:
        self.columns = dict(columns)
        self._blocks: dict[str, list[np.ndarray]] = {c: [] for c in self.columns}
        self._rows = 0

    def append(self, n: int, **values: Any) -> None:
        """Append ``n`` rows; each value is an array of length ``n`` or a scalar broadcast to it."""
        if n == 0:
            return
        missing = set(self.columns) - set(values)
        if missing:
            raise KeyError(f"missing columns {sorted(missing)}")
        for name, dtype in self.columns.items():
            v = values[name]
            arr = np.full(n, v, dtype=dtype) if np.ndim(v) == 0 else np.asarray(v, dtype=dtype)
            if len(arr) != n:
                raise ValueError(f"column {name}: {len(arr)} values for {n} rows")
            self._blocks[name].append(arr)
        self._rows += n

    def __len__(self) -> int:
        return self._rows

    def to_frame(self) -> pd.DataFrame:
        """The log as a DataFrame with the declared dtypes (strings as ``object``)."""
        data = {}
        for name, dtype in self.columns.items():
            blocks = self._blocks[name]
            data[name] = np.concatenate(blocks) if blocks else np.zeros(0, dtype=dtype)
        return pd.DataFrame(data)


TRUTH_COLUMNS = {
    "camera": object,
    "frame": np.int64,
    "time": np.float64,
    "person_id": np.int64,
    "left": np.float64,
    "top": np.float64,
    "width": np.float64,
    "height": np.float64,
    "visibility": np.float64,
    "x": np.float64,
    "y": np.float64,
}
DETECTION_COLUMNS = {
    "camera": object,
    "frame": np.int64,
    "time": np.float64,
    "det_index": np.int64,
    "left": np.float64,
    "top": np.float64,
    "width": np.float64,
    "height": np.float64,
    "score": np.float64,
    "person_id": np.int64,
}
TRACK_COLUMNS = {
    "camera": object,
    "frame": np.int64,
    "time": np.float64,
    "track_id": np.int64,
    "global_id": np.int64,
    "left": np.float64,
    "top": np.float64,
    "width": np.float64,
    "height": np.float64,
}
WORLD_COLUMNS = {
    "time": np.float64,
    "person_id": np.int64,
    "x": np.float64,
    "y": np.float64,
    "heading": np.float64,
}
PLATFORM_COLUMNS = {
    "time": np.float64,
    "sensor": object,
    "x": np.float64,
    "y": np.float64,
    "z": np.float64,
    "yaw": np.float64,
    "pitch": np.float64,
    "roll": np.float64,
}
MESSAGE_COLUMNS = {
    "id": np.int64,
    "src": object,
    "dst": object,
    "kind": object,
    "bytes": np.int64,
    "hops": np.int64,
    "sent_at": np.float64,
    "delivered_at": np.float64,
    "dropped_reason": object,
    "via": object,
    "tx": np.int64,
}


class RunLogs:
    """All of a run's logs."""

    def __init__(self) -> None:
        self.truth = ColumnLog(TRUTH_COLUMNS)
        self.detections = ColumnLog(DETECTION_COLUMNS)
        self.tracks = ColumnLog(TRACK_COLUMNS)
        self.world = ColumnLog(WORLD_COLUMNS)
        self.platforms = ColumnLog(PLATFORM_COLUMNS)


def boxes_columns(boxes: np.ndarray) -> dict[str, np.ndarray]:
    """``(n, 4)`` ltwh boxes → the four table columns."""
    return {"left": boxes[:, 0], "top": boxes[:, 1], "width": boxes[:, 2], "height": boxes[:, 3]}


def messages_frame(records: list[Any]) -> pd.DataFrame:
    """The ``messages`` table from :class:`~simnet.network.base.MessageRecord` objects."""
    log = ColumnLog(MESSAGE_COLUMNS)
    if records:
        cols = {c: [getattr(r, c) for r in records] for c in MESSAGE_COLUMNS}
        log.append(len(records), **cols)
    return log.to_frame()
