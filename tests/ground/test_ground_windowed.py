"""Ground-plane metrics scored in windows of frames equal the whole-sequence computation."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pandas as pd
import pytest

from analysis.clear import ClearCounts, clear_counts_and_coverage
from analysis.ground_metrics import (
    _MIN_SIM,
    _rmse,
    align_ground,
    ground_from_windows,
    ground_metrics,
    ground_sequence_metrics,
)
from analysis.identity import CoOccurrence, co_occurrence, identity_counts
from analysis.windows import stream_windows, table_batches


def _tables() -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """Two cameras, four people over 60 frames; tracks 0.1-0.9 m off, an id change every
    15 frames, 10 % of positions missing, global ids shared by two tracks."""
    rng = np.random.default_rng(8)
    truth, ground = [], []
    for cam, people in (("a", (1, 2, 3)), ("b", (2, 3, 4))):
        for f in range(1, 61):
            for p in people:
                x, y = 1.5 * p + 0.02 * f, 0.8 * p
                truth.append((cam, f, p, x, y))
                if rng.random() < 0.9:
                    track = 10 * p + f // 15 + (100 if cam == "b" else 0)
                    dx, dy = rng.normal(0.0, 0.4, 2)
                    ground.append((cam, f, track, x + dx, y + dy))
    truth_df = pd.DataFrame(truth, columns=["camera", "frame", "person_id", "x", "y"])
    ground_df = pd.DataFrame(ground, columns=["camera", "frame", "track_id", "x", "y"])
    tracks = ground_df[["camera", "frame", "track_id"]].copy()
    tracks["final_global_id"] = tracks["track_id"] % 7
    return truth_df, ground_df, tracks


def _whole(truth: pd.DataFrame, ground: pd.DataFrame, tracks: pd.DataFrame) -> dict:
    """The whole-sequence reference: every camera aligned at once."""
    keyed = ground.merge(tracks, on=["camera", "frame", "track_id"], how="left")
    per_cam, clear, parts, sse, n, n_gt, n_res = {}, ClearCounts(), [], 0.0, 0, 0, 0
    for cam in ("a", "b"):
        gt = truth[truth.camera == cam][["frame", "person_id", "x", "y"]].to_numpy(float)
        res = ground[ground.camera == cam][["frame", "track_id", "x", "y"]].to_numpy(float)
        glob = keyed[keyed.camera == cam][["frame", "final_global_id", "x", "y"]].to_numpy(float)
        per_cam[cam] = ground_sequence_metrics(gt, res)
        seq = align_ground(gt, glob, 1.0, True)
        clear = clear + clear_counts_and_coverage(seq, _MIN_SIM)[0]
        parts.append(co_occurrence(seq, _MIN_SIM))
        s, k = _rmse(seq, 1.0)
        sse, n, n_gt, n_res = sse + s, n + k, n_gt + seq.n_gt, n_res + seq.n_res
    ident = identity_counts(CoOccurrence.concat(parts), n_gt, n_res).scores()
    scores = clear.scores()
    keys = ("MOTA", "MOTP", "IDSW", "FP", "FN", "Recall", "Precision")
    multicam = {**ident, **{k: scores[k] for k in keys}, "RMSE": np.sqrt(sse / n), "Cameras": 2}
    return {"threshold_m": 1.0, "cameras": per_cam, "multicam": multicam}


@pytest.mark.parametrize("frames", [1, 4, None])
def test_windowed_ground_metrics_equal_whole_sequence(frames: int | None) -> None:
    truth, ground, tracks = _tables()
    ref = _whole(truth, ground, tracks)
    assert ref["multicam"]["IDSW"] > 0 and ref["cameras"]["a"]["FN"] > 0

    def windows(cam: str) -> Iterator[tuple[pd.DataFrame, ...]]:
        streams = {
            "truth": table_batches(truth[truth.camera == cam], 5),
            "ground": table_batches(ground[ground.camera == cam], 7),
            "tracks": table_batches(tracks[tracks.camera == cam], 3),
        }
        return stream_windows(streams, frames, rows=10)

    assert ground_from_windows(["a", "b"], windows) == ref
    assert ground_metrics(truth, ground, tracks) == ref
