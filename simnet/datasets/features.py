"""Precomputed per-detection appearance features (``.npy`` or ``.parquet``).

Rows align with the data rows of the detection file they belong to (``det.txt`` order,
0-based, blank and comment lines not counted):

- ``.npy``: an array of shape ``(n_rows, D)``;
- ``.parquet``: either numeric columns ``f0 … f{D-1}`` or one list column ``feature``, plus an
  optional integer column ``row`` giving the detection row of each feature row (otherwise
  rows are in file order and must number ``n_rows``).

Features are returned as float32 and L2-normalised (trackers expect unit vectors).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pandas as pd

from simnet.errors import InputError


def _normalise(x: np.ndarray) -> np.ndarray:
    norm = np.linalg.norm(x, axis=1, keepdims=True)
    return (x / np.maximum(norm, 1e-12)).astype(np.float32)


def _from_parquet(path: Path, n_rows: int) -> np.ndarray:
    df = pd.read_parquet(path)
    cols = sorted(
        (c for c in df.columns if re.fullmatch(r"f\d+", str(c))), key=lambda c: int(c[1:])
    )
    if cols:
        if [int(c[1:]) for c in cols] != list(range(len(cols))):
            raise InputError("feature columns must be f0 … f{D-1} without gaps", path)
        feats = df[cols].to_numpy(dtype=np.float64)
    elif "feature" in df.columns:
        try:
            feats = np.stack([np.asarray(v, dtype=np.float64) for v in df["feature"]])
        except ValueError as err:
            raise InputError(f"column feature: {err}", path, key="feature") from None
    else:
        raise InputError("expected columns f0 … f{D-1} or a list column 'feature'", path)
    if "row" not in df.columns:
        if len(feats) != n_rows:
            raise InputError(f"{len(feats)} feature rows for {n_rows} detections", path)
        return feats
    rows = df["row"].to_numpy()
    if not np.issubdtype(rows.dtype, np.integer) or (rows < 0).any() or (rows >= n_rows).any():
        raise InputError(f"column row: must be integers in 0..{n_rows - 1}", path, key="row")
    if len(np.unique(rows)) != len(rows):
        raise InputError("column row: duplicate detection rows", path, key="row")
    out = np.full((n_rows, feats.shape[1]), np.nan)
    out[rows] = feats
    return out


def load_features(path: str | Path, n_rows: int) -> np.ndarray:
    """Features ``(n_rows, D)`` float32, unit norm; rows without a feature are NaN.

    Raises
    ------
    InputError
        Missing file, unknown extension, wrong row count or shape, non-finite values.
    """
    path = Path(path)
    if not path.is_file():
        raise InputError("feature file not found", path)
    if path.suffix == ".npy":
        try:
            feats = np.load(path, allow_pickle=False)
        except ValueError as err:
            raise InputError(f"not a numeric .npy array: {err}", path) from None
        if feats.ndim != 2 or len(feats) != n_rows:
            raise InputError(f"expected shape ({n_rows}, D), got {feats.shape}", path)
        feats = feats.astype(np.float64)
    elif path.suffix == ".parquet":
        feats = _from_parquet(path, n_rows)
    else:
        raise InputError(f"unknown feature file type {path.suffix!r} (.npy or .parquet)", path)
    present = ~np.isnan(feats).all(axis=1)
    bad = np.flatnonzero(present & ~np.isfinite(feats).all(axis=1))
    if len(bad):
        raise InputError(f"non-finite feature values at detection row {bad[0]}", path)
    out = np.full(feats.shape, np.nan, np.float32)
    out[present] = _normalise(feats[present])
    return out
