"""Stable output ids across changes of the reporting hypothesis."""

from __future__ import annotations

import numpy as np

from trackers.output_ids import StableIds


def test_labels_keep_ids_and_new_labels_get_fresh_ones() -> None:
    ids = StableIds()
    a = np.array([[0, 0, 10, 20], [100, 0, 10, 20]], float)
    assert ids.assign(np.array([7, 9]), a).tolist() == [1, 2]
    assert ids.assign(np.array([9, 7]), a[::-1]).tolist() == [2, 1]
    far = np.array([[500, 500, 10, 20]], float)
    assert ids.assign(np.array([11]), far).tolist() == [3]


def test_relabelled_person_inherits_vanished_id() -> None:
    ids = StableIds()
    boxes = np.array([[0, 0, 10, 20], [100, 0, 10, 20]], float)
    ids.assign(np.array([1, 2]), boxes)
    # The new best hypothesis calls the second person 5: same place, id 2 vanished → inherit.
    out = ids.assign(np.array([1, 5]), boxes + 1.0)
    assert out.tolist() == [1, 2]
    # And the mapping sticks for label 5.
    assert ids.assign(np.array([5]), boxes[1:] + 2.0).tolist() == [2]


def test_ids_unique_even_with_conflicting_labels() -> None:
    ids = StableIds()
    boxes = np.array([[0, 0, 10, 20], [50, 0, 10, 20]], float)
    ids.assign(np.array([1, 2]), boxes)
    ids.assign(np.array([3]), boxes[1:])  # label 3 inherits id 2
    out = ids.assign(np.array([2, 3]), boxes)
    assert len(set(out.tolist())) == 2
    ids.forget(np.array([2, 3]))
    assert ids.known_labels().tolist() == [1]


def test_retain_drops_every_other_label() -> None:
    ids = StableIds()
    ids.assign(np.array([1, 2, 3]), np.array([[0, 0, 10, 20], [50, 0, 10, 20], [99, 0, 1, 2]]))
    ids.retain(np.array([3, 1, 1, 8]))
    assert sorted(ids.known_labels().tolist()) == [1, 3]
    assert ids.mapping() == {1: 1, 3: 3}
