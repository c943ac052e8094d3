"""The DeepSORT-style tracker: cascade matching, re-identification after a gap."""

from __future__ import annotations

import numpy as np

from analysis.evaluate import evaluate_sequence
from tests.trackers.synthetic_walkers import run_tracker, walkers_sequence
from trackers import Detections, make_tracker
from trackers.appearance import AppearanceTracker, min_cost_matching


def test_min_cost_matching_rejects_expensive_pairs() -> None:
    cost = np.array([[0.1, 0.5], [np.inf, 0.15], [0.05, 0.9]])
    pairs = min_cost_matching(cost, 0.2)
    assert sorted(map(tuple, pairs.tolist())) == [(1, 1), (2, 0)]
    assert min_cost_matching(np.zeros((0, 3)), 0.2).shape == (0, 2)


def _det(box, feat) -> Detections:
    return Detections(np.array([box], float), np.ones(1), np.array([feat], np.float32))


def test_reidentifies_after_occlusion_where_iou_fails() -> None:
    # One walker moving 20 px/frame, hidden for 4 frames: on return the IoU with its last box
    # is 0, but the Kalman gate and the stored appearance bring its id back.
    feat = np.zeros(8, np.float32)
    feat[0] = 1.0
    other = np.zeros(8, np.float32)
    other[1] = 1.0
    tracker = AppearanceTracker(max_age=10)
    ids = []
    for k in range(14):
        box = (100.0 + 20 * k, 100.0, 40.0, 100.0)
        dets = Detections.empty(8) if 5 <= k < 9 else _det(box, feat)
        ids.append(tracker.step(dets, 0.1).track_ids.tolist())
    assert ids[2:5] == [[1], [1], [1]]
    assert ids[9:] == [[1]] * 5
    # A differently-looking person at the predicted place does not inherit the id.
    tracker2 = AppearanceTracker(max_age=10)
    for k in range(9):
        box = (100.0 + 20 * k, 100.0, 40.0, 100.0)
        dets = Detections.empty(8) if 5 <= k < 8 else _det(box, feat if k < 5 else other)
        out = tracker2.step(dets, 0.1)
    assert 1 not in out.track_ids.tolist()


def test_five_walkers() -> None:
    gt, frames = walkers_sequence(5, 100, np.random.default_rng(5))
    m = evaluate_sequence(gt, run_tracker(make_tracker("appearance"), frames))
    assert m["IDF1"] >= 0.95 and m["IDSW"] == 0


def test_gallery_is_full_kind_with_budget() -> None:
    _, frames = walkers_sequence(2, 6, np.random.default_rng(6), p_detect=1.0)
    tracker = AppearanceTracker(budget=4)
    for d in frames:
        tracker.step(d, 0.1)
    snap = tracker.gallery()
    assert snap.kind == "full" and snap.bins.shape == (2, 4, 32)
    assert snap.counts.tolist() == [[1, 1, 1, 1], [1, 1, 1, 1]]
