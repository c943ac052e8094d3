"""The windowed metrics pass holds a window of rows, not the sequence: its peak memory
(``tracemalloc``, every NumPy and pandas allocation) does not grow with the number of frames.

A synthetic camera (10 people crossing, a tracker with jittered boxes, dropped rows and an
identity switch every 250 frames) is generated batch by batch, as a streamed table is read,
and scored over 400 and over 800 frames (about 4 and 8 windows of 1,000 rows). The
whole-sequence computation on the same rows is measured too, to show the check can fail:
its peak doubles with the frames.
"""

from __future__ import annotations

import tracemalloc
from collections.abc import Callable, Iterator

import numpy as np
import pandas as pd
import pytest

from analysis import exact_sum
from analysis.camera_stream import CameraScorer, mot_rows, score_camera
from analysis.evaluate import evaluate_aligned
from analysis.frames import align_sequence
from analysis.windows import frame_windows

PEOPLE = 10
BATCH_FRAMES = 40


def _batches(n_frames: int, tracker: bool) -> Iterator[pd.DataFrame]:
    """The camera's truth (or track) rows, :data:`BATCH_FRAMES` frames per batch."""
    for start in range(1, n_frames + 1, BATCH_FRAMES):
        frame = np.repeat(np.arange(start, min(start + BATCH_FRAMES, n_frames + 1)), PEOPLE)
        person = np.tile(np.arange(PEOPLE), len(frame) // PEOPLE)
        left = 18.0 * person + 40.0 * np.sin(frame / 60.0 + person)
        top = 5.0 * person
        ident = person + 100
        if tracker:
            rng = np.random.default_rng(start)
            left = left + rng.normal(0.0, 2.0, len(left))
            ident = person + PEOPLE * ((frame // 250) % 4)
            keep = rng.random(len(frame)) > 0.05
            frame, ident, left, top = frame[keep], ident[keep], left[keep], top[keep]
        out = pd.DataFrame({"frame": frame, "left": left, "top": top + 0.0})
        out["width"], out["height"] = 20.0, 40.0
        out["track_id" if tracker else "person_id"] = ident
        out["global_id"] = ident % 3
        yield out


def _windowed(n_frames: int) -> dict[str, float]:
    def windows() -> Iterator[tuple[pd.DataFrame, pd.DataFrame]]:
        return frame_windows(_batches(n_frames, False), _batches(n_frames, True), rows=1000)

    scorer = score_camera(windows, CameraScorer(0.5, ("global_id",)))
    try:
        return scorer.scores()
    finally:
        scorer.close()


def _whole(n_frames: int) -> dict[str, float]:
    truth = pd.concat(_batches(n_frames, False), ignore_index=True)
    tracks = pd.concat(_batches(n_frames, True), ignore_index=True)
    seq = align_sequence(mot_rows(truth, "person_id"), mot_rows(tracks, "track_id"))
    return evaluate_aligned(seq)


def _peak(fn: Callable[[int], dict[str, float]], n_frames: int) -> tuple[int, dict[str, float]]:
    """Peak traced bytes of ``fn(n_frames)`` and its result."""
    tracemalloc.start()
    try:
        out = fn(n_frames)
        return tracemalloc.get_traced_memory()[1], out
    finally:
        tracemalloc.stop()


def test_windowed_peak_memory_is_flat_in_frames(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(exact_sum, "SPILL_VALUES", 2048)  # match IoUs go to disk early
    monkeypatch.setattr(exact_sum, "SUM_VALUES", 1024)  # and are summed in small chunks
    _windowed(100)  # warm-up: first-call allocations (caches, lazy imports) are not counted
    short, short_scores = _peak(_windowed, 400)
    long, long_scores = _peak(_windowed, 800)
    whole_short, whole_short_scores = _peak(_whole, 400)
    whole_long, _ = _peak(_whole, 800)
    assert short_scores == whole_short_scores  # the same figures
    assert long_scores["GT_Dets"] == 2 * short_scores["GT_Dets"]
    # windowed: within 10 % (per-identity state and the dict of pairs grow a little)
    assert long <= 1.10 * short, (short, long)
    # the whole-sequence pass holds every row: it grows ~2x, so the check above can fail
    assert whole_long >= 1.7 * whole_short, (whole_short, whole_long)
    assert long < whole_long / 2
