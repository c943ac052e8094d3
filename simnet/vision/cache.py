"""The per-detection feature cache: one Parquet file per (sequence, box source, models).

Layout (one row per box of the source file, in file order)::

    frame int64 (1-based)   row int64 (0-based data row of gt.txt / det.txt)   id int64
    left, top, width, height, score float64
    rs_x, rs_y, rs_conf, ls_x, ls_y, ls_conf, rh_x, rh_y, rh_conf, lh_x, lh_y, lh_conf float64
    s2t float64 (NaN where undefined)
    feature fixed_size_list<float32>[D]

The schema metadata key ``simnet`` holds JSON: ``format``, ``version``, ``key`` (SHA-256 of
everything that determines the content: the box file's and the frames' digests, the
embedder's and pose estimator's configs), ``dim`` and the human-readable inputs. A file
whose ``key`` equals the key of a new request is a cache hit: nothing is recomputed.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from simnet.errors import InputError
from trackers.orientation import s2t_ratio

CACHE_FORMAT = "simnet.features"
CACHE_VERSION = 1
_META_KEY = b"simnet"
KEYPOINT_COLUMNS: tuple[str, ...] = tuple(
    f"{part}_{c}" for part in ("rs", "ls", "rh", "lh") for c in ("x", "y", "conf")
)
BOX_COLUMNS = ("left", "top", "width", "height")


class FeatureCacheError(InputError):
    """A feature file that is missing, foreign or malformed."""


@dataclass(frozen=True)
class FeatureTable:
    """Features and keypoints of the boxes of one camera.

    Attributes
    ----------
    frame, row, ids : ndarray, shape (n,), int64
    boxes : ndarray, shape (n, 4), float64
    score : ndarray, shape (n,), float64
    features : ndarray, shape (n, D), float32
    keypoints : ndarray, shape (n, 4, 3), float64
        (Rs, Ls, Rh, Lh) x (x, y, conf); confidence 0 where no pose was found or pose
        estimation was off.
    meta : dict
        The file's metadata (see the module docstring).
    """

    frame: np.ndarray
    row: np.ndarray
    ids: np.ndarray
    boxes: np.ndarray
    score: np.ndarray
    features: np.ndarray
    keypoints: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.frame)

    @property
    def s2t(self) -> np.ndarray:
        """S2T ratio ``(n,)`` of each box (NaN where undefined)."""
        return s2t_ratio(self.keypoints)

    def by_row(self, n_rows: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Features and keypoints indexed by source-file row.

        Returns
        -------
        features : ndarray, shape (n_rows, D), float32
        keypoints : ndarray, shape (n_rows, 4, 3)
        present : ndarray, shape (n_rows,), bool
            Rows that have an entry in the table.
        """
        if len(self.row) and (self.row.min() < 0 or self.row.max() >= n_rows):
            raise FeatureCacheError(
                f"rows run to {int(self.row.max())}, but the box file has {n_rows} rows",
                file=self.meta.get("path"),
                key="row",
            )
        feats = np.zeros((n_rows, self.features.shape[1]), np.float32)
        kps = np.zeros((n_rows, 4, 3))
        present = np.zeros(n_rows, bool)
        feats[self.row] = self.features
        kps[self.row] = self.keypoints
        present[self.row] = True
        return feats, kps, present


def cache_key(parts: dict[str, Any]) -> str:
    """SHA-256 of the canonical JSON of ``parts``."""
    text = json.dumps(parts, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def write_feature_table(path: str | Path, table: FeatureTable, meta: dict[str, Any]) -> Path:
    """Write ``table`` with ``meta`` (atomically: temporary file, then rename)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    n, dim = table.features.shape
    cols: dict[str, Any] = {
        "frame": pa.array(table.frame, pa.int64()),
        "row": pa.array(table.row, pa.int64()),
        "id": pa.array(table.ids, pa.int64()),
    }
    for j, name in enumerate(BOX_COLUMNS):
        cols[name] = pa.array(table.boxes[:, j], pa.float64())
    cols["score"] = pa.array(table.score, pa.float64())
    flat_kp = table.keypoints.reshape(n, 12)
    for j, name in enumerate(KEYPOINT_COLUMNS):
        cols[name] = pa.array(flat_kp[:, j], pa.float64())
    cols["s2t"] = pa.array(s2t_ratio(table.keypoints), pa.float64())
    values = pa.array(np.ascontiguousarray(table.features, np.float32).reshape(-1), pa.float32())
    cols["feature"] = pa.FixedSizeListArray.from_arrays(values, dim)
    full_meta = {"format": CACHE_FORMAT, "version": CACHE_VERSION, "dim": int(dim), **meta}
    arrow = pa.table(cols).replace_schema_metadata({_META_KEY: json.dumps(full_meta).encode()})
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
    try:
        pq.write_table(arrow, tmp, compression="zstd")
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def read_meta(path: str | Path) -> dict[str, Any] | None:
    """The ``simnet`` metadata of a feature file, or None if absent/unreadable."""
    try:
        schema = pq.read_schema(path)
    except (OSError, pa.ArrowException):
        return None
    raw = (schema.metadata or {}).get(_META_KEY)
    if raw is None:
        return None
    try:
        meta = json.loads(raw)
    except json.JSONDecodeError:
        return None
    return meta if isinstance(meta, dict) and meta.get("format") == CACHE_FORMAT else None


def read_feature_table(path: str | Path) -> FeatureTable:
    """Read a feature file written by :func:`write_feature_table`.

    Raises
    ------
    FeatureCacheError
        Missing file, not a simnet feature file, wrong version, or missing columns (the
        message names the file and the column).
    """
    path = Path(path)
    if not path.is_file():
        raise FeatureCacheError("feature file not found", file=path)
    meta = read_meta(path)
    if meta is None:
        raise FeatureCacheError("not a simnet feature file (no 'simnet' metadata)", file=path)
    if meta.get("version") != CACHE_VERSION:
        raise FeatureCacheError(f"unsupported version {meta.get('version')}", file=path)
    table = pq.read_table(path)
    needed = ("frame", "row", "id", *BOX_COLUMNS, "score", *KEYPOINT_COLUMNS, "feature")
    missing = [c for c in needed if c not in table.column_names]
    if missing:
        raise FeatureCacheError("missing column", file=path, key=missing[0])
    n = table.num_rows
    dim = int(meta.get("dim", 0))
    feature = table.column("feature").combine_chunks()
    if not pa.types.is_fixed_size_list(feature.type) or feature.type.list_size != dim:
        raise FeatureCacheError(
            f"expected fixed-size lists of {dim} floats", file=path, key="feature"
        )
    feats = feature.flatten().to_numpy(zero_copy_only=False).astype(np.float32).reshape(n, dim)

    def col(name: str) -> np.ndarray:
        return table.column(name).to_numpy()

    meta = {**meta, "path": str(path)}
    return FeatureTable(
        frame=col("frame").astype(np.int64),
        row=col("row").astype(np.int64),
        ids=col("id").astype(np.int64),
        boxes=np.stack([col(c) for c in BOX_COLUMNS], axis=1).astype(np.float64),
        score=col("score").astype(np.float64),
        features=feats,
        keypoints=np.stack([col(c) for c in KEYPOINT_COLUMNS], axis=1).reshape(n, 4, 3),
        meta=meta,
    )


def _umask() -> int:
    """The process's file-creation mask."""
    mask = os.umask(0)
    os.umask(mask)
    return mask
