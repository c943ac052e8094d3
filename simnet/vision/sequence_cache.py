"""Per-sequence caches of BlazePose keypoints and embedder features, one array per box row.

A replay with real appearance (``sensors[i].appearance: {kind: image}``) needs, for every row
of a sequence's ``gt/gt.txt`` or ``det/det.txt``, the re-ID feature of the row's crop and the
shoulder/hip keypoints BlazePose finds in it. Both are computed once and cached as ``.npy``
arrays indexed by the 0-based data row of the box file, keyed separately:

- keypoints: ``<cache>/<sequence>/<source>-pose-<key>.npy`` ``(n_rows, 4, 3)``, the key a
  SHA-256 of the box file, the frames and the pose estimator's settings;
- features: ``<cache>/<sequence>/<source>-<embedder>-<key>.npy`` ``(n_rows, D)`` float32,
  the key of the box file, the frames and the embedder's config (which holds the weights'
  SHA-256 for a trained network).

So switching embedders never recomputes the pose, and a changed weights file or box file is
a cache miss, never a stale hit. Files are written atomically (temporary file, then rename).
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from simnet.vision.boxes import BoxRows, sequence_boxes
from simnet.vision.cache import cache_key
from simnet.vision.embedders.base import Embedder
from simnet.vision.embedders.weights import file_sha256
from simnet.vision.extract import frames_digest
from simnet.vision.frames import open_frames
from simnet.vision.pose import PoseEstimator

ProgressFn = Callable[[int, int], None]
"""``progress(done_frames, total_frames)``."""

CACHE_VERSION = 1


def _inputs(seq_dir: Path, source: str) -> dict[str, Any]:
    box_file = seq_dir / source / f"{source}.txt"
    return {
        "version": CACHE_VERSION,
        "sequence": seq_dir.name,
        "source": source,
        "boxes_sha256": file_sha256(box_file),
        "frames": frames_digest(seq_dir),
    }


def pose_path(seq_dir: Path, source: str, pose: PoseEstimator, cache: Path) -> Path:
    """Where the keypoints of ``source`` boxes of ``seq_dir`` are cached."""
    key = cache_key({**_inputs(seq_dir, source), "pose": pose.config()})
    return Path(cache) / seq_dir.name / f"{source}-pose-{key[:16]}.npy"


def feature_path(seq_dir: Path, source: str, embedder: Embedder, cache: Path) -> Path:
    """Where the features of ``source`` boxes of ``seq_dir`` by ``embedder`` are cached."""
    key = cache_key({**_inputs(seq_dir, source), "embedder": embedder.config()})
    return Path(cache) / seq_dir.name / f"{source}-{embedder.kind}-{key[:16]}.npy"


def _save(path: Path, array: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".npy", dir=path.parent)
    os.close(fd)
    try:
        np.save(tmp, array)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _per_frame(
    seq_dir: Path,
    rows: BoxRows,
    fn: Callable[[np.ndarray, np.ndarray], np.ndarray],
    out: np.ndarray,
    progress: ProgressFn | None,
) -> np.ndarray:
    """Fill ``out[row]`` with ``fn(image, boxes)`` frame by frame."""
    frames = open_frames(seq_dir)
    wanted = np.unique(rows.frame)
    try:
        for done, (k, image) in enumerate(frames.iter_frames(wanted), start=1):
            m = np.flatnonzero(rows.frame == k)
            out[rows.row[m]] = fn(image, rows.boxes[m])
            if progress is not None:
                progress(done, len(wanted))
    finally:
        frames.close()
    return out


def sequence_keypoints(
    seq_dir: str | Path,
    source: str,
    pose: PoseEstimator,
    cache: str | Path,
    progress: ProgressFn | None = None,
) -> np.ndarray:
    """BlazePose keypoints ``(n_rows, 4, 3)`` of every row of the box file (cached).

    Parameters
    ----------
    seq_dir : path
        MOTChallenge sequence folder with a video or images.
    source : str
        ``gt`` or ``det``.
    pose : PoseEstimator
    cache : path
        Cache folder.
    progress : callable, optional
        Called after each frame of a computation (not on a cache hit).
    """
    seq_dir = Path(seq_dir)
    path = pose_path(seq_dir, source, pose, Path(cache))
    if path.is_file():
        return np.load(path)
    rows = sequence_boxes(seq_dir, source)
    out = _per_frame(seq_dir, rows, pose.keypoints, np.zeros((len(rows), 4, 3)), progress)
    _save(path, out)
    return out


def sequence_features(
    seq_dir: str | Path,
    source: str,
    embedder: Embedder,
    cache: str | Path,
    progress: ProgressFn | None = None,
) -> np.ndarray:
    """Embedder features ``(n_rows, D)`` float32 of every row of the box file (cached).

    Parameters are those of :func:`sequence_keypoints`, with the ``embedder`` instead of the
    pose estimator.
    """
    seq_dir = Path(seq_dir)
    path = feature_path(seq_dir, source, embedder, Path(cache))
    if path.is_file():
        return np.load(path)
    rows = sequence_boxes(seq_dir, source)
    out = np.zeros((len(rows), embedder.dim), np.float32)
    _per_frame(seq_dir, rows, embedder.embed_boxes, out, progress)
    _save(path, out)
    return out
