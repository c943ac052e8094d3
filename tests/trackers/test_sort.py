"""SORT on hand-built sequences with exactly known outcomes."""

from __future__ import annotations

import numpy as np

from trackers import Detections, make_tracker
from trackers.sort import SortTracker, associate


def _frame(*boxes: tuple[float, float, float, float], scores: list[float] | None = None):
    b = np.array(boxes, dtype=float).reshape(-1, 4)
    return Detections(b, np.ones(len(b)) if scores is None else np.array(scores))


def test_two_crossing_boxes_keep_their_ids() -> None:
    # A walks right, B walks left 30 px lower; they overlap for several frames mid-sequence.
    tracker = make_tracker("sort")
    for k in range(20):
        a = (0.0 + 15 * k, 100.0, 40.0, 100.0)
        b = (285.0 - 15 * k, 130.0, 40.0, 100.0)
        # Alternate the row order so det_index is exercised.
        rows = (a, b) if k % 2 == 0 else (b, a)
        out = tracker.step(_frame(*rows), dt=0.04)
        # Every frame reports both: frames 1-3 by the warm-up rule, later by the hit streak.
        assert sorted(out.track_ids.tolist()) == [1, 2]
        row_of = dict(zip(out.track_ids.tolist(), out.det_index.tolist(), strict=True))
        assert row_of[1] == (0 if k % 2 == 0 else 1)  # id 1 is always A
        assert row_of[2] == (1 if k % 2 == 0 else 0)  # id 2 is always B


def test_gap_resets_hit_streak_and_min_hits_gates_output() -> None:
    tracker = SortTracker()  # max_age 1, min_hits 3
    box = (100.0, 100.0, 40.0, 100.0)
    shown: list[list[int]] = []
    for k in range(12):
        dets = _frame() if k in (5, 8, 9) else _frame(box)
        shown.append(tracker.step(dets, dt=1.0).track_ids.tolist())
    # Frames 1-5 (k=0..4): reported (warm-up for k<3, then streak >= 3).
    assert shown[:5] == [[1]] * 5
    # k=5: no detection, track coasts unreported. k=6: matched again but the streak restarts
    # at 1; k=7: streak 2 -> still hidden.
    assert shown[5:8] == [[], [], []]
    # k=8, 9: two missing frames > max_age 1 -> track 1 dies after k=9's step.
    assert shown[8:10] == [[], []]
    # k=10: a new track (id 2) is born; k=11: streak 1 -> hidden.
    assert shown[10:] == [[], []]


def test_new_track_reported_after_min_hits() -> None:
    tracker = SortTracker(min_hits=3)
    first = (0.0, 0.0, 30.0, 60.0)
    second = (400.0, 0.0, 30.0, 60.0)
    ids = []
    for k in range(8):
        boxes = [first] if k < 4 else [first, second]
        ids.append(sorted(tracker.step(_frame(*boxes), 1.0).track_ids.tolist()))
    # The second box is born at k=4 (not in warm-up); matched at k=5,6,7 -> streak 1,2,3.
    assert ids[4:] == [[1], [1], [1], [1, 2]]


def test_min_score_filters_and_det_index_refers_to_input_rows() -> None:
    tracker = SortTracker(min_score=0.5)
    boxes = ((0.0, 0.0, 20.0, 40.0), (100.0, 0.0, 20.0, 40.0), (200.0, 0.0, 20.0, 40.0))
    out = tracker.step(_frame(*boxes, scores=[0.9, 0.1, 0.8]), 1.0)
    assert sorted(out.det_index.tolist()) == [0, 2]
    np.testing.assert_allclose(out.boxes[np.argsort(out.det_index)], np.array(boxes)[[0, 2]])


def test_reported_box_is_kalman_state() -> None:
    tracker = SortTracker()
    tracker.step(_frame((0.0, 0.0, 20.0, 40.0)), 1.0)
    out = tracker.step(_frame((10.0, 0.0, 20.0, 40.0)), 1.0)
    # Predicted centre variance: P0_u + P0_u' + Q_u = 10 + 10000 + 1 (the velocity couples in);
    # with R_u = 1 the gain is 10011 / 10012. Area and aspect are re-measured unchanged, so
    # the width stays 20 and left = centre - 10.
    centre = 10.0 + 10.0 * 10011 / 10012
    np.testing.assert_allclose(out.boxes[0], [centre - 10.0, 0.0, 20.0, 40.0], rtol=1e-12)


def test_associate_rejects_low_iou_and_uses_hungarian() -> None:
    iou = np.array([[0.6, 0.5], [0.55, 0.1]])
    matches, ud, ut = associate(iou, 0.3)
    # Hungarian maximizes the total: (0,1)+(1,0) = 1.05 > (0,0)+(1,1) = 0.7.
    assert sorted(map(tuple, matches.tolist())) == [(0, 1), (1, 0)]
    assert len(ud) == len(ut) == 0
    matches, ud, ut = associate(np.array([[0.2]]), 0.3)
    assert len(matches) == 0 and ud.tolist() == [0] and ut.tolist() == [0]
