"""Windowed scoring (analysis.camera_stream) equals the whole-sequence computation exactly.

Every metric is compared with ``==`` (floats to the last bit) against the whole-sequence
functions (:func:`analysis.evaluate.evaluate_aligned`, :func:`analysis.multicam.multicam_part`,
:func:`analysis.agreement.camera_agreement`), on MOT15 with TrackEval's reference tracker
output and a perturbed ground truth, at window sizes from one frame up, and on hand-built
cases whose identity switch, fragmentation and continuity conflict fall exactly on a window
boundary.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis import exact_sum
from analysis.agreement import AgreementStream, camera_agreement, covered_rows
from analysis.camera_stream import CameraScorer, relabel_res, score_camera
from analysis.evaluate import evaluate_aligned, evaluate_sequence
from analysis.frames import align_sequence, keep_gt_rows
from analysis.motio import read_mot_file
from analysis.multicam import multicam_combine, multicam_part
from analysis.run_metrics import RunOutputError, RunScorer
from analysis.windows import FrameOrderError, frame_windows, table_batches
from tests.analysis.helpers import rows, walker
from tests.analysis.test_reference import TRACKEVAL

BOX = ["left", "top", "width", "height"]


def truth_frame(gt: np.ndarray) -> pd.DataFrame:
    """MOTChallenge ground-truth rows as a run's ``truth`` table (one camera)."""
    gt = keep_gt_rows(gt)
    out = pd.DataFrame({"frame": gt[:, 0].astype(np.int64), "person_id": gt[:, 1].astype(np.int64)})
    out[BOX] = gt[:, 2:6]
    out["time"] = out["frame"] * 0.1
    out["camera"] = "c"
    return out


def track_frame(res: np.ndarray, n_global: int = 3) -> pd.DataFrame:
    """Tracker rows as a ``tracks`` table; global ids shared by several tracks at once."""
    out = pd.DataFrame(
        {"frame": res[:, 0].astype(np.int64), "track_id": res[:, 1].astype(np.int64)}
    )
    out[BOX] = res[:, 2:6]
    out["global_id"] = out["track_id"] % n_global
    out["final_global_id"] = out["track_id"] % (n_global + 1)
    out["time"] = out["frame"] * 0.1
    out["camera"] = "c"
    return out


def windowed(
    truth: pd.DataFrame, tracks: pd.DataFrame, frames: int | None, rows_: int, batch: int
) -> CameraScorer:
    def windows() -> Iterator[tuple[pd.DataFrame, pd.DataFrame]]:
        return frame_windows(
            table_batches(truth, batch), table_batches(tracks, batch), frames=frames, rows=rows_
        )

    scorer = CameraScorer(0.5, ("global_id", "final_global_id"))
    return score_camera(windows, scorer)


def whole(truth: pd.DataFrame, tracks: pd.DataFrame) -> tuple[dict, dict]:
    """The whole-sequence scores and multi-camera parts (the reference)."""
    gt = rows(truth[["frame", "person_id", *BOX]].itertuples(index=False))
    res = rows(tracks[["frame", "track_id", *BOX]].itertuples(index=False))
    seq = align_sequence(gt, res)
    parts = {
        c: multicam_part(relabel_res(seq, res, tracks[c].to_numpy(np.int64)))
        for c in ("global_id", "final_global_id")
    }
    return evaluate_aligned(seq), parts


# (frames per window, rows read ahead per stream, batch rows): one frame, a few frames,
# windows cut by rows mid-sequence, batches that split frames
WINDOWS = [(1, 5, 3), (7, 100, 64), (None, 30, 11), (None, 1 << 16, 1000)]


def assert_same(truth: pd.DataFrame, tracks: pd.DataFrame) -> dict[str, float]:
    """Every window size gives the whole-sequence scores and parts; the scores."""
    ref_scores, ref_parts = whole(truth, tracks)
    for frames, ahead, batch in WINDOWS:
        scorer = windowed(truth, tracks, frames, ahead, batch)
        assert scorer.scores() == ref_scores, (frames, ahead, batch)
        parts = scorer.parts()
        for c, part in ref_parts.items():
            assert multicam_combine({"c": parts[c]}) == multicam_combine({"c": part})
            assert parts[c].clear == part.clear
            np.testing.assert_array_equal(parts[c].coverage.labels, part.coverage.labels)
            np.testing.assert_array_equal(parts[c].coverage.tracked, part.coverage.tracked)
            np.testing.assert_array_equal(parts[c].co_occurrence.count, part.co_occurrence.count)
    return ref_scores


@pytest.mark.parametrize("name", ["TUD-Campus", "TUD-Stadtmitte"])
def test_mot15_reference_tracker_windowed_equals_whole(mot15: Path, name: str) -> None:
    gt = read_mot_file(mot15 / name / "gt" / "gt.txt")
    res = read_mot_file(mot15 / name / "ref" / "test.txt")
    got = assert_same(truth_frame(gt), track_frame(res))  # = every windowed result
    for key, value in TRACKEVAL[name].items():
        assert got[key] == pytest.approx(value, abs=1e-6), key


def test_mot15_perturbed_ground_truth_windowed_equals_whole(mot15: Path) -> None:
    """A crowded sequence with many conflict frames: jittered boxes, dropped rows, id
    switches every 40 frames and false positives."""
    gt = keep_gt_rows(read_mot_file(mot15 / "PETS09-S2L1" / "gt" / "gt.txt"))
    gt = gt[gt[:, 0] <= 150]
    rng = np.random.default_rng(3)
    res = gt[rng.random(len(gt)) > 0.1].copy()
    res[:, 2:4] += rng.normal(0, 3.0, (len(res), 2))
    res[:, 1] += 100 * (res[:, 0] // 40)
    fp = res[rng.random(len(res)) < 0.15].copy()
    fp[:, 2] += rng.normal(0, 8.0, len(fp))
    fp[:, 1] = 5000 + np.arange(len(fp))
    res = np.vstack([res, fp])
    res = res[np.argsort(res[:, 0], kind="stable")]
    assert_same(truth_frame(gt), track_frame(res, 7))


def _hand_case() -> tuple[pd.DataFrame, pd.DataFrame]:
    """Three people over frames 1-10, the boundary of 5-frame windows after frame 5.

    A: track 1 in frames 1-5, track 2 in 6-10 (an identity switch at the boundary);
    B: track 3 except frame 5 (a fragmentation across the boundary);
    C: track 4 exact in 1-5 and 2 px off in 6-10 (IoU 720/880), track 5 exact in 6-10:
    the continuity bonus keeps track 4 (no switch) only if the match of frame 5 is carried.
    """
    f1, f2 = range(1, 6), range(6, 11)
    gt = (
        walker(1, range(1, 11), 0)
        + walker(2, range(1, 11), 0, 100)
        + walker(3, range(1, 11), 0, 200)
    )
    res = walker(1, f1, 0) + walker(2, f2, 0)
    res += walker(3, [1, 2, 3, 4, 6, 7, 8, 9, 10], 0, 100)
    res += walker(4, f1, 0, 200) + walker(4, f2, 2, 200) + walker(5, f2, 0, 200)
    return truth_frame(rows(gt)), track_frame(rows(sorted(res)))


def test_hand_built_switch_at_window_boundary() -> None:
    truth, tracks = _hand_case()
    ref, _ = whole(truth, tracks)
    for frames in (1, 2, 3, 5, 10):
        got = windowed(truth, tracks, frames, 4, 2).scores()
        assert got == ref
        assert (got["IDSW"], got["Frag"], got["FP"], got["FN"]) == (1, 1, 5, 1)
        assert (got["MT"], got["PT"], got["ML"]) == (3, 0, 0)
        assert got["MOTA"] == pytest.approx(23 / 30)
        assert got["MOTP"] == pytest.approx((24 + 5 * 720 / 880) / 29)
        assert (got["IDTP"], got["IDFP"], got["IDFN"]) == (24, 10, 6)
        assert got["IDF1"] == pytest.approx(0.75)
    assert_same(truth, tracks)


def test_run_scorer_one_frame_windows_equal_default_windows() -> None:
    truth, tracks = _hand_case()
    truth2, tracks2 = truth.assign(camera="d"), tracks.assign(camera="d")
    truth2 = truth2[truth2.frame > 2]
    both_t, both_h = pd.concat([truth, truth2]), pd.concat([tracks, tracks2])
    results = []
    for frames in (None, 1, 3):
        scorer = RunScorer(final_ids=True, window_frames=frames)
        for cam in ("c", "d"):
            scorer.add(cam, both_t[both_t.camera == cam], both_h[both_h.camera == cam])
        results.append(scorer.result())
    assert results[0] == results[1] == results[2]
    assert results[0]["cameras"]["c"] == evaluate_sequence(
        rows(truth[["frame", "person_id", *BOX]].itertuples(index=False)),
        rows(tracks[["frame", "track_id", *BOX]].itertuples(index=False)),
    )


def test_agreement_stream_equals_camera_agreement() -> None:
    truth, tracks = _hand_case()
    ref = camera_agreement(covered_rows(truth, tracks))
    for frames in (1, 4):
        stream = AgreementStream()
        for t, h in frame_windows(table_batches(truth, 3), table_batches(tracks, 3), frames):
            stream.add(covered_rows(t, h))
        got = stream.result()
        for field in ("person", "first", "final", "label_person", "label", "label_first"):
            np.testing.assert_array_equal(getattr(got, field), getattr(ref, field))
    assert AgreementStream().result().person.shape == (0,)


def test_frames_going_backwards_are_an_error() -> None:
    truth, tracks = _hand_case()
    shuffled = [tracks.iloc[10:], tracks.iloc[:10]]  # a later batch holds earlier frames
    with pytest.raises(FrameOrderError, match="tracks: rows are not in frame order"):
        list(frame_windows(table_batches(truth), iter(shuffled)))
    scorer = RunScorer()
    with pytest.raises(RunOutputError, match="camera c: tracks: rows are not in frame order"):
        scorer.add_windows("c", lambda: frame_windows(table_batches(truth), iter(shuffled)))


def test_windows_never_split_a_frame() -> None:
    truth, tracks = _hand_case()
    seen_t, seen_h, last = [], [], 0
    for t, h in frame_windows(table_batches(truth, 4), table_batches(tracks, 3), rows=5):
        frames = np.concatenate([t.frame.to_numpy(), h.frame.to_numpy()])
        assert len(frames) and frames.min() > last
        last = int(frames.max())
        seen_t.append(t)
        seen_h.append(h)
    in_frame_order = truth.iloc[np.argsort(truth.frame.to_numpy(), kind="stable")]
    pd.testing.assert_frame_equal(
        pd.concat(seen_t, ignore_index=True), in_frame_order.reset_index(drop=True)
    )
    pd.testing.assert_frame_equal(pd.concat(seen_h, ignore_index=True), tracks)


def _masked(values: np.ndarray) -> np.ndarray:
    """``values`` masked by three thresholds, shape (3, n) (as HOTA masks by alpha)."""
    masks = np.array([0.2, 0.5, 0.9])
    return (values[np.newaxis, :] >= masks[:, np.newaxis]) * values[np.newaxis, :]


def test_stream_sum_equals_numpy_sum(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """NumPy's pairwise sum reproduced over streamed chunks, spilled to disk."""
    monkeypatch.setattr(exact_sum, "SPILL_VALUES", 1000)
    rng = np.random.default_rng(1)
    for n in (0, 1, 7, 8, 9, 127, 128, 129, 1000, 4097, 20011):
        values = rng.random(n) * 10.0 ** rng.integers(-3, 6, n)
        acc = exact_sum.StreamSum(tmp_path)
        for part in np.array_split(values, max(1, n // 333)):
            acc.add(part)
        assert acc.total() == float(values.sum()), n
        np.testing.assert_array_equal(acc.totals(_masked), _masked(values).sum(axis=1))
        acc.close()
    assert not list(tmp_path.iterdir())
