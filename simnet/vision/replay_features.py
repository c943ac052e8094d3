"""Real appearance for replays: the crops' features and BlazePose keypoints per det.txt row.

``sensors[i].appearance: {kind: image, embedder: cnn | colour_hist, weights: …}`` on a
dataset world with video gives every recorded detection — true or false positive — the
feature of its own crop and the keypoints BlazePose finds in it, from the per-sequence
caches of :mod:`simnet.vision.sequence_cache` (computed on first use, with a progress bar).
Only the rows the (virtual) camera replays are computed.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simnet.errors import InputError
from simnet.vision.embedders.base import Embedder

COLOUR_HIST_INPUT = (64, 128)  # crop size px of the calibrated colour-histogram preset


def build_image_embedder(kind: str, weights: str | None, base_dir: Path, key: str) -> Embedder:
    """The embedder of an ``appearance: {kind: image}`` section.

    Raises
    ------
    InputError
        Missing or unloadable weights (located at ``key``), or the vision extra missing.
    """
    from simnet.vision import deps

    if not deps.available("cv2"):
        raise InputError(deps.MISSING_EXTRA, key=key)
    if kind == "colour_hist":
        from simnet.vision.embedders.color_hist import ColorHistEmbedder

        return ColorHistEmbedder(input_size=COLOUR_HIST_INPUT)
    from simnet.vision.embedders.factory import EmbedderConfig, build_embedder

    try:
        return build_embedder(EmbedderConfig(kind="torch", weights=weights), base_dir)
    except InputError as exc:
        raise InputError(exc.reason, key=f"{key}.weights") from None


def image_appearance(
    seq_dir: Path,
    rows: np.ndarray,
    embedder: Embedder,
    pose: bool,
    cache: Path,
    quiet: bool = False,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Features ``(n_det_rows, D)`` (NaN outside ``rows``) and keypoints (or None).

    Parameters
    ----------
    seq_dir : Path
        The recorded sequence folder (with its video or images).
    rows : ndarray, int
        The det.txt data rows to compute.
    embedder : Embedder
    pose : bool
        Also run BlazePose (keypoints of rows outside ``rows`` are 0).
    cache : Path
        Cache folder.
    quiet : bool
        No progress bar.
    """
    from simnet.vision.sequence_cache import ProgressBar, sequence_features, sequence_keypoints

    def run(what: str, fn):  # type: ignore[no-untyped-def]
        if quiet:
            return fn(None)
        with ProgressBar(f"{seq_dir.name} det: {what}") as bar:
            return fn(bar)

    feats = run(
        embedder.kind,
        lambda bar: sequence_features(seq_dir, "det", embedder, cache, bar, rows=rows),
    )
    kps = None
    if pose:
        from simnet.vision.pose import PoseEstimator

        kps = run(
            "pose",
            lambda bar: sequence_keypoints(seq_dir, "det", PoseEstimator(), cache, bar, rows=rows),
        )
    return feats, kps
