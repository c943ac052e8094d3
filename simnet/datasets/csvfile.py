"""Generic CSV track files: one row per box, column names chosen by the scenario.

The file has a header line. Required columns: frame (1-based integer), id (integer >= 1 for
ground truth; may be absent in detection files), left, top, width, height (px, sizes >= 0).
Optional: world x and y (m), a camera column (multi-camera files; else the whole file is one
camera named after the file), and a score column (detections; default 1).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from simnet.datasets.tables import BoxTable
from simnet.errors import InputError
from simnet.world.config import CsvColumnsConfig


def _numeric(df: pd.DataFrame, col: str, path: Path) -> np.ndarray:
    values = pd.to_numeric(df[col], errors="coerce").to_numpy(dtype=np.float64)
    bad = np.flatnonzero(~np.isfinite(values))
    if len(bad):
        i = int(bad[0])
        raise InputError(f"not a finite number: {df[col].iloc[i]!r}", path, line=i + 2, key=col)
    return values


def _check(values: np.ndarray, ok: np.ndarray, path: Path, col: str, rule: str) -> None:
    bad = np.flatnonzero(~ok)
    if len(bad):
        i = int(bad[0])
        raise InputError(f"{rule}, got {values[i]:g}", path, line=i + 2, key=col)


def read_csv_tracks(
    path: str | Path, columns: CsvColumnsConfig, detections: bool = False
) -> dict[str, BoxTable]:
    """Read a CSV track (or detection) file into one table per camera.

    Parameters
    ----------
    path : str or Path
    columns : CsvColumnsConfig
        Column names.
    detections : bool
        A detection file: ids optional (default -1), scores read from ``columns.score``.

    Returns
    -------
    dict of str to BoxTable
        Keyed by camera (the camera column's values as text, or the file stem).

    Raises
    ------
    InputError
        Missing file or column, non-numeric value, frame < 1 or not an integer, id < 1 in
        ground truth, negative width or height; naming the file, line (header = line 1) and
        column.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("CSV file not found", path)
    try:
        df = pd.read_csv(path, skipinitialspace=True)
    except (pd.errors.ParserError, UnicodeDecodeError) as err:
        raise InputError(f"cannot parse CSV: {err}", path) from None
    need = [columns.frame, columns.left, columns.top, columns.width, columns.height]
    if not detections:
        need.append(columns.id)
    optional = [c for c in (columns.x, columns.y, columns.camera, columns.score) if c]
    for col in need + optional:
        if col not in df.columns:
            raise InputError(f"missing column {col!r} (have {list(df.columns)})", path, key=col)
    frame = _numeric(df, columns.frame, path)
    _check(
        frame,
        (frame >= 1) & (frame == np.floor(frame)),
        path,
        columns.frame,
        "must be an integer >= 1",
    )
    boxes = np.stack([_numeric(df, c, path) for c in need[1:5]], axis=1)
    for k, col in ((2, columns.width), (3, columns.height)):
        _check(boxes[:, k], boxes[:, k] >= 0, path, col, "must be >= 0")
    n = len(df)
    ids = np.full(n, -1.0)
    if columns.id in df.columns:
        ids = _numeric(df, columns.id, path)
        rule = ids == np.floor(ids) if detections else (ids >= 1) & (ids == np.floor(ids))
        _check(ids, rule, path, columns.id, "must be an integer" + ("" if detections else " >= 1"))
    xy = np.full((n, 2), np.nan)
    if columns.x and columns.y:
        xy = np.stack([_numeric(df, columns.x, path), _numeric(df, columns.y, path)], axis=1)
    score = _numeric(df, columns.score, path) if columns.score else np.ones(n)
    table = BoxTable.build(frame, boxes, ids=ids, score=score, xy=xy)
    if not columns.camera:
        return {path.stem: table}
    cams = df[columns.camera].astype(str).to_numpy()
    order = table.source_row  # build() keeps source_row = file row; table is frame-sorted
    cam_sorted = cams[order]
    return {c: table.select(cam_sorted == c) for c in sorted(set(cams))}
