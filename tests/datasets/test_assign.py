"""Identity assignment of replayed detections by IoU >= 0.5."""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import numpy as np

from simnet.datasets.assign import assign_identities, assign_table, match_to_truth
from simnet.datasets.mot import load_mot_sequence
from trackers.geometry import iou_matrix


def test_threshold_is_inclusive() -> None:
    gt = np.array([[0.0, 0.0, 4.0, 1.0]])
    half = np.array([[0.0, 0.0, 2.0, 1.0]])  # intersection 2, union 4: IoU exactly 0.5
    assert iou_matrix(half, gt)[0, 0] == 0.5
    assert assign_identities(half, gt, np.array([7]))[0] == 7
    less = np.array([[0.0, 0.0, 1.9, 1.0]])
    assert assign_identities(less, gt, np.array([7]))[0] == -1


def test_one_to_one_and_optimal_not_greedy() -> None:
    gt = np.array([[0.0, 0.0, 10.0, 10.0], [2.0, 0.0, 10.0, 10.0]])
    det = np.array([[1.0, 0.0, 10.0, 10.0], [-1.5, 0.0, 10.0, 10.0]])
    iou = iou_matrix(det, gt)
    assert iou[0, 0] > iou[1, 0] > 0.5 and iou[0, 1] > 0.5 and iou[1, 1] < 0.5
    # greedy would give det 0 -> gt 0 and leave det 1 unmatched
    assert match_to_truth(det, gt).tolist() == [1, 0]
    assert assign_identities(det, gt, np.array([5, 6])).tolist() == [6, 5]
    assert match_to_truth(np.zeros((0, 4)), gt).shape == (0,)
    assert assign_identities(det, np.zeros((0, 4)), np.zeros(0)).tolist() == [-1, -1]


def test_tud_matching_is_maximum_cardinality(mot15: Path) -> None:
    seq = load_mot_sequence(mot15 / "TUD-Stadtmitte")
    assert seq.det is not None
    ids = assign_table(seq.det, seq.gt)
    for f in seq.det.frames[::10]:
        d, g = seq.det.at(int(f)), seq.gt.at(int(f))
        iou = iou_matrix(seq.det.boxes[d], seq.gt.boxes[g])
        graph = nx.Graph()
        graph.add_edges_from(
            (("d", i), ("g", j)) for i, j in zip(*np.nonzero(iou >= 0.5), strict=True)
        )
        best = len(nx.max_weight_matching(graph, maxcardinality=True))
        assert int((ids[d] >= 0).sum()) == best
        got = ids[d][ids[d] >= 0]
        assert len(set(got.tolist())) == len(got)
        assert set(got.tolist()) <= set(seq.gt.ids[g].tolist())
    assert 0.7 < (ids >= 0).mean() < 1.0  # most public detections are people, some are not
