"""``simnet features extract``: boxes of a sequence through pose and embedder, once.

Every box of ``gt/gt.txt`` or ``det/det.txt`` is cropped from its frame, embedded, and (unless
pose estimation is off) given shoulder and hip keypoints; the result is a feature file
(:mod:`simnet.vision.cache`) keyed by frame and source row. A request whose inputs (box
file, frames, embedder and pose settings) match an existing file's key is a cache hit.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from simnet.vision.boxes import BoxRows, sequence_boxes
from simnet.vision.cache import (
    CACHE_VERSION,
    FeatureTable,
    cache_key,
    read_meta,
    write_feature_table,
)
from simnet.vision.embedders.base import Embedder
from simnet.vision.embedders.weights import file_sha256
from simnet.vision.frames import ImageFolderFrames, open_frames
from simnet.vision.pose import PoseEstimator

ProgressFn = Callable[[int, int], None]
"""``progress(done_frames, total_frames)``."""


@dataclass(frozen=True)
class ExtractResult:
    """Outcome of one extraction.

    Attributes
    ----------
    path : Path
        The feature file.
    n_boxes : int
        Rows in it.
    cache_hit : bool
        True when the existing file was reused.
    seconds : float
        Wall time.
    """

    path: Path
    n_boxes: int
    cache_hit: bool
    seconds: float


def frames_digest(seq_dir: Path) -> dict[str, Any]:
    """What identifies the frames of a sequence (video digest, or image names and sizes)."""
    frames = open_frames(seq_dir)
    try:
        if isinstance(frames, ImageFolderFrames):
            files = sorted(frames.folder.glob(f"*{frames.ext}"))
            listing = [(f.name, f.stat().st_size) for f in files]
            return {"images": cache_key({"files": listing}), "n": len(files)}
        return {"video": file_sha256(frames.path), "name": frames.path.name}
    finally:
        frames.close()


def request_key(
    seq_dir: Path, source: str, embedder: Embedder, pose: PoseEstimator | None
) -> tuple[str, dict[str, Any]]:
    """The cache key of an extraction and the inputs it was computed from."""
    box_file = seq_dir / source / f"{source}.txt"
    parts = {
        "version": CACHE_VERSION,
        "sequence": seq_dir.name,
        "source": source,
        "boxes_sha256": file_sha256(box_file),
        "frames": frames_digest(seq_dir),
        "embedder": embedder.config(),
        "pose": None if pose is None else pose.config(),
    }
    return cache_key(parts), parts


def compute_features(
    seq_dir: Path,
    rows: BoxRows,
    embedder: Embedder,
    pose: PoseEstimator | None,
    progress: ProgressFn | None = None,
) -> FeatureTable:
    """Features and keypoints of every row, frame by frame."""
    feats = np.zeros((len(rows), embedder.dim), np.float32)
    kps = np.zeros((len(rows), 4, 3))
    frames = open_frames(seq_dir)
    wanted = np.unique(rows.frame)
    try:
        for done, (k, image) in enumerate(frames.iter_frames(wanted), start=1):
            m = np.flatnonzero(rows.frame == k)
            feats[m] = embedder.embed_boxes(image, rows.boxes[m])
            if pose is not None:
                kps[m] = pose.keypoints(image, rows.boxes[m])
            if progress is not None:
                progress(done, len(wanted))
    finally:
        frames.close()
    return FeatureTable(rows.frame, rows.row, rows.ids, rows.boxes, rows.score, feats, kps)


def extract_features(
    seq_dir: str | Path,
    out: str | Path,
    embedder: Embedder,
    pose: PoseEstimator | None,
    source: str = "gt",
    force: bool = False,
    progress: ProgressFn | None = None,
) -> ExtractResult:
    """Write (or reuse) the feature file of one sequence.

    Parameters
    ----------
    seq_dir : path
        MOTChallenge sequence folder with images or a video.
    out : path
        Feature file to write (Parquet).
    embedder : Embedder
    pose : PoseEstimator or None
        None: keypoints are all zero (confidence 0).
    source : str
        ``gt`` or ``det``.
    force : bool
        Recompute even when the cache key matches.
    progress : callable, optional
        Called after each frame.

    Returns
    -------
    ExtractResult
    """
    start = time.perf_counter()
    seq_dir, out = Path(seq_dir), Path(out)
    rows = sequence_boxes(seq_dir, source)
    key, parts = request_key(seq_dir, source, embedder, pose)
    meta = read_meta(out) if out.is_file() else None
    if not force and meta is not None and meta.get("key") == key:
        return ExtractResult(out, len(rows), True, time.perf_counter() - start)
    table = compute_features(seq_dir, rows, embedder, pose, progress)
    write_feature_table(out, table, {"key": key, "inputs": parts})
    return ExtractResult(out, len(table), False, time.perf_counter() - start)
