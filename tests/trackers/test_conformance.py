"""One conformance suite run over every registered tracker (Gymnasium style)."""

from __future__ import annotations

import numpy as np
import pytest

from trackers import Detections, GallerySnapshot, TrackFrame, make_tracker
from trackers.registry import available_trackers

TRACKERS = available_trackers()


def _frames(rng: np.random.Generator, n_frames: int, n_people: int) -> list[Detections]:
    """Random walkers with features and keypoints; the last 3 frames are empty."""
    pos = rng.uniform(0, 1500, (n_people, 2))
    vel = rng.normal(0, 5, (n_people, 2))
    feats = rng.normal(size=(n_people, 16))
    feats /= np.linalg.norm(feats, axis=1, keepdims=True)
    out = []
    for f in range(n_frames):
        boxes = np.c_[pos + f * vel, np.full(n_people, 30.0), np.full(n_people, 80.0)]
        kps = np.zeros((n_people, 4, 3))
        kps[:, :, 0] = boxes[:, :1] + [[20, 10, 20, 10]]
        kps[:, :, 1] = boxes[:, 1:2] + [[20, 20, 50, 50]]
        kps[:, :, 2] = 1.0
        out.append(Detections(boxes, rng.uniform(0.5, 1, n_people), feats.astype(np.float32), kps))
    return out + [Detections.empty(16, keypoints=True)] * 3


def _check_frame(out: TrackFrame, n_det: int) -> None:
    assert isinstance(out, TrackFrame)
    assert len(np.unique(out.track_ids)) == len(out.track_ids)
    assert (out.track_ids >= 1).all()
    assert np.isfinite(out.boxes).all()
    assert ((out.det_index >= -1) & (out.det_index < n_det)).all()
    matched = out.det_index[out.det_index >= 0]
    assert len(np.unique(matched)) == len(matched)


def _run(name: str, frames: list[Detections], seed: int = 0) -> list[TrackFrame]:
    tracker = make_tracker(name, rng=np.random.default_rng(seed))
    outs = []
    for d in frames:
        out = tracker.step(d, 0.1)
        _check_frame(out, len(d))
        outs.append(out)
    snap = tracker.gallery()
    assert isinstance(snap, GallerySnapshot)
    assert snap.bins.ndim == 3 and snap.counts.shape == snap.bins.shape[:2]
    assert len(snap.track_ids) == len(snap.last_boxes) == len(snap.last_frames)
    assert np.isfinite(snap.bins).all()
    return outs


@pytest.mark.parametrize("name", TRACKERS)
def test_empty_frames(name: str) -> None:
    outs = _run(name, [Detections.empty()] * 5)
    assert all(len(o) == 0 for o in outs)


@pytest.mark.parametrize("name", TRACKERS)
def test_one_detection_then_disappearance(name: str) -> None:
    box = Detections(
        np.array([[10.0, 20.0, 30.0, 80.0]]), np.ones(1), np.ones((1, 4), np.float32) / 2, None
    )
    outs = _run(name, [box] * 6 + [Detections.empty(4)] * 40)
    if name != "none":
        assert any(len(o) == 1 for o in outs[:6])
    assert len(outs[-1]) == 0  # the track has stopped being reported


@pytest.mark.parametrize("name", TRACKERS)
def test_fifty_detections(name: str) -> None:
    frames = _frames(np.random.default_rng(1), 12, 50)
    outs = _run(name, frames)
    assert all(len(o) <= 50 for o in outs)
    assert all(len(o) == 0 for o in outs[-3:]) or name == "none"


@pytest.mark.parametrize("name", TRACKERS)
def test_deterministic_under_seed_and_reset(name: str) -> None:
    frames = _frames(np.random.default_rng(2), 15, 8)
    a = _run(name, frames, seed=5)
    b = _run(name, frames, seed=5)
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x.track_ids, y.track_ids)
        np.testing.assert_array_equal(x.boxes, y.boxes)
    tracker = make_tracker(name, rng=np.random.default_rng(5))
    for d in frames:
        tracker.step(d, 0.1)
    tracker.reset()
    assert len(tracker.gallery()) == 0
    if name != "none":
        first = tracker.step(frames[0], 0.1)
        assert (first.track_ids <= len(frames[0])).all()  # ids restart


@pytest.mark.parametrize("name", TRACKERS)
def test_without_features_or_keypoints(name: str) -> None:
    frames = [Detections(d.boxes, d.scores) for d in _frames(np.random.default_rng(3), 8, 5)]
    _run(name, frames)
