"""Cross-sensor association: known matchings, thresholds, one-to-one, time gating."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from trackers.association import affinity, match, time_gate
from trackers.gallery import cross_distance


def test_known_best_matching_is_found() -> None:
    rng = np.random.default_rng(0)
    D, L = 16, 3
    people = rng.standard_normal((5, L, D)).astype(np.float32)
    perm = np.array([3, 0, 4, 1, 2])
    own = people
    remote = people[perm] + 0.01 * rng.standard_normal((5, L, D)).astype(np.float32)
    counts = np.ones((5, L), np.int64)
    dist = cross_distance(own, counts, remote, counts, "orientation")
    rows, cols = match(dist, threshold=1.0)
    np.testing.assert_array_equal(rows, np.arange(5))
    np.testing.assert_array_equal(perm[cols], np.arange(5))


def test_pair_above_threshold_stays_unmatched() -> None:
    dist = np.array([[0.2, 0.9], [0.9, 0.7]])
    rows, cols = match(dist, threshold=0.5)
    assert rows.tolist() == [0] and cols.tolist() == [0]


def test_maximum_weight_is_not_minimum_distance() -> None:
    # sum of exp(-d): (0,0)+(1,1) = e^0 + e^-3 = 1.0498 > (0,1)+(1,0) = 2 e^-1 = 0.7358,
    # while sum of d prefers the second (2 < 3).
    dist = np.array([[0.0, 1.0], [1.0, 3.0]])
    rows, cols = match(dist, threshold=10.0)
    assert list(zip(rows.tolist(), cols.tolist(), strict=True)) == [(0, 0), (1, 1)]
    assert np.isclose(affinity(dist)[0, 0], 1.0)


def test_infinite_distance_never_matches() -> None:
    dist = np.array([[np.inf, 0.3], [np.inf, 0.1]])
    rows, cols = match(dist, threshold=1.0)
    assert 0 not in cols.tolist()
    assert len(rows) == 1


def test_time_gate() -> None:
    gated = time_gate(
        np.array([0.0, 10.0]),
        np.array([5.0, 20.0]),
        np.array([4.0, 21.0]),
        np.array([8.0, 30.0]),
        tolerance=0.5,
    )
    # [0,5] vs [4,8] overlap 1 s > 0.5: gated; [0,5] vs [21,30]: no overlap
    # [10,20] vs [4,8]: none; [10,20] vs [21,30]: none
    assert gated.tolist() == [[True, False], [False, False]]


@settings(max_examples=200, deadline=None)
@given(
    arrays(
        np.float64,
        st.tuples(st.integers(0, 7), st.integers(0, 7)),
        elements=st.one_of(st.floats(0, 3), st.just(np.inf)),
    ),
    st.floats(0.05, 3),
)
def test_matching_is_one_to_one_and_within_threshold(dist: np.ndarray, thr: float) -> None:
    rows, cols = match(dist, thr)
    assert len(set(rows.tolist())) == len(rows)
    assert len(set(cols.tolist())) == len(cols)
    assert np.all(dist[rows, cols] <= thr)
    # maximal: no unmatched row/col pair could still be added within the threshold
    free_r = np.setdiff1d(np.arange(dist.shape[0]), rows)
    free_c = np.setdiff1d(np.arange(dist.shape[1]), cols)
    if len(free_r) and len(free_c):
        assert not np.any(dist[np.ix_(free_r, free_c)] <= thr)
