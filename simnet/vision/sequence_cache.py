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


def _subset(rows: np.ndarray | None) -> dict[str, Any]:
    if rows is None:
        return {}
    return {"rows": cache_key({"r": np.unique(rows).tolist()})}


def pose_path(
    seq_dir: Path, source: str, pose: PoseEstimator, cache: Path, rows: np.ndarray | None = None
) -> Path:
    """Where the keypoints of ``source`` boxes of ``seq_dir`` are cached."""
    key = cache_key({**_inputs(seq_dir, source), **_subset(rows), "pose": pose.config()})
    return Path(cache) / seq_dir.name / f"{source}-pose-{key[:16]}.npy"


def feature_path(
    seq_dir: Path, source: str, embedder: Embedder, cache: Path, rows: np.ndarray | None = None
) -> Path:
    """Where the features of ``source`` boxes of ``seq_dir`` by ``embedder`` are cached."""
    key = cache_key({**_inputs(seq_dir, source), **_subset(rows), "embedder": embedder.config()})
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
    rows: np.ndarray | None = None,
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
    rows : ndarray, optional
        Compute only these 0-based data rows (the others stay 0: no pose); a subset has its
        own cache file.
    """
    seq_dir = Path(seq_dir)
    path = pose_path(seq_dir, source, pose, Path(cache), rows)
    if path.is_file():
        return np.load(path)
    boxes = sequence_boxes(seq_dir, source)
    out = np.zeros((len(boxes), 4, 3))
    _per_frame(seq_dir, _pick(boxes, rows), pose.keypoints, out, progress)
    _save(path, out)
    return out


def _pick(boxes: BoxRows, rows: np.ndarray | None) -> BoxRows:
    if rows is None:
        return boxes
    return boxes.select(np.isin(boxes.row, np.asarray(rows, dtype=np.int64)))


def sequence_features(
    seq_dir: str | Path,
    source: str,
    embedder: Embedder,
    cache: str | Path,
    progress: ProgressFn | None = None,
    rows: np.ndarray | None = None,
) -> np.ndarray:
    """Embedder features ``(n_rows, D)`` float32 of every row of the box file (cached).

    Parameters are those of :func:`sequence_keypoints`, with the ``embedder`` instead of the
    pose estimator; rows outside a ``rows`` subset are NaN.
    """
    seq_dir = Path(seq_dir)
    path = feature_path(seq_dir, source, embedder, Path(cache), rows)
    if path.is_file():
        return np.load(path)
    boxes = sequence_boxes(seq_dir, source)
    fill = 0.0 if rows is None else np.nan
    out = np.full((len(boxes), embedder.dim), fill, np.float32)
    _per_frame(seq_dir, _pick(boxes, rows), embedder.embed_boxes, out, progress)
    _save(path, out)
    return out


def default_cache() -> Path:
    """The feature cache folder: ``$SIMNET_CACHE``, else ``~/.cache/simnet``."""
    env = os.environ.get("SIMNET_CACHE")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "simnet"


class ProgressBar:
    """A ``rich`` progress bar on stderr as a :data:`ProgressFn` (silent when not a terminal).

    Use as a context manager: ``with ProgressBar("PETS09-S2L1 det: pose") as bar:``.
    """

    def __init__(self, description: str) -> None:
        from rich.console import Console
        from rich.progress import Progress

        self._progress = Progress(console=Console(stderr=True), transient=True)
        self._description = description
        self._task: Any = None

    def __enter__(self) -> ProgressBar:
        self._progress.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._progress.stop()

    def __call__(self, done: int, total: int) -> None:
        if self._task is None:
            self._task = self._progress.add_task(self._description, total=total)
        self._progress.update(self._task, completed=done)
