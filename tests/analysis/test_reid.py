"""Re-ID rank-1 / mAP on features with known answers, and the seeded split."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.reid import REID_COLUMNS, reid_study, score_representation, split_gallery_query
from trackers.gallery import GallerySpec, empty_arrays, gallery_add


def test_identical_query_and_gallery_is_perfect() -> None:
    rng = np.random.default_rng(1)
    feats = rng.normal(size=(6, 16))
    labels = np.arange(6) + 10
    score = score_representation(labels, feats[:, None, :], np.ones((6, 1)), feats, labels)
    assert (score.rank1, score.mean_ap, score.gallery_size, score.n_queries) == (1.0, 1.0, 6, 6)


def test_known_rank1_and_map() -> None:
    # identity 1: bins at x=0 and x=10; identity 2: one bin at x=1 (second bin empty)
    bins = np.array([[[0.0, 0.0], [10.0, 0.0]], [[1.0, 0.0], [99.0, 99.0]]])
    counts = np.array([[3, 2], [4, 0]])
    queries = np.array([[0.2, 0.0], [0.9, 0.0], [0.7, 0.0]])
    score = score_representation(np.array([1, 2]), bins, counts, queries, np.array([1, 2, 1]))
    # q0: ranked (1, 2, 1) -> AP (1 + 2/3)/2; q1: ranked (2, 1, 1) -> AP 1;
    # q2: ranked (2, 1, 1) -> AP (1/2 + 2/3)/2, and a rank-1 miss
    assert score.rank1 == pytest.approx(2 / 3)
    assert score.mean_ap == pytest.approx(((1 + 2 / 3) / 2 + 1 + (1 / 2 + 2 / 3) / 2) / 3)
    assert score.gallery_size == 3


def test_query_without_gallery_identity_is_left_out() -> None:
    bins = np.zeros((1, 1, 2))
    score = score_representation(
        np.array([1]), bins, np.ones((1, 1)), np.zeros((2, 2)), np.array([1, 7])
    )
    assert score.n_queries == 1 and score.rank1 == 1.0


def test_split_is_per_identity_and_seeded() -> None:
    ids = np.repeat([1, 2, 3, 4], [10, 5, 1, 20])
    a = split_gallery_query(ids, np.random.default_rng(4))
    b = split_gallery_query(ids, np.random.default_rng(4))
    np.testing.assert_array_equal(a, b)
    for ident, n_gallery in ((1, 8), (2, 4), (3, 1), (4, 16)):
        assert a[ids == ident].sum() == n_gallery
    c = split_gallery_query(ids, np.random.default_rng(5))
    assert not np.array_equal(a, c)


def _mean_builder(features: np.ndarray, s2t: np.ndarray, ids: np.ndarray):
    labels, inverse = np.unique(ids, return_inverse=True)
    sums = np.zeros((len(labels), features.shape[1]))
    np.add.at(sums, inverse, features)
    counts = np.bincount(inverse)
    return labels, (sums / counts[:, None])[:, None, :], counts[:, None]


def _full_builder(features: np.ndarray, s2t: np.ndarray, ids: np.ndarray):
    labels, inverse = np.unique(ids, return_inverse=True)
    n_max = np.bincount(inverse).max()
    bins = np.zeros((len(labels), n_max, features.shape[1]))
    counts = np.zeros((len(labels), n_max), np.int64)
    for k in range(len(labels)):
        rows = features[inverse == k]
        bins[k, : len(rows)] = rows
        counts[k, : len(rows)] = 1
    return labels, bins, counts


def test_study_table() -> None:
    rng = np.random.default_rng(2)
    centers = rng.normal(size=(5, 8)) * 5
    ids = np.repeat(np.arange(5), 20)
    feats = centers[ids] + rng.normal(size=(100, 8)) * 0.1
    table = reid_study(
        feats, np.full(100, np.nan), ids, {"mean": _mean_builder, "full": _full_builder}, rng
    )
    assert tuple(table.columns) == REID_COLUMNS
    assert list(table["representation"]) == ["mean", "full"]
    assert (table["rank1"] == 1.0).all() and (table["n_queries"] == 20).all()
    assert list(table["gallery_size"]) == [5, 80]


def gallery_builder(spec: GallerySpec, rng: np.random.Generator):
    """Adapter from trackers.gallery to reid_study's builder protocol (one gallery per id)."""

    def build(features: np.ndarray, s2t: np.ndarray, ids: np.ndarray):
        labels, inverse = np.unique(ids, return_inverse=True)
        arrays = empty_arrays((len(labels),), spec, features.shape[1])
        slots = spec.assign(s2t, rng)
        order = np.argsort(inverse, kind="stable")
        starts = np.searchsorted(inverse[order], np.arange(len(labels)))
        rank = np.empty(len(ids), np.int64)
        rank[order] = np.arange(len(ids)) - starts[inverse[order]]
        for r in range(int(rank.max()) + 1):  # full galleries take one feature per track per call
            pick = rank == r
            gallery_add(arrays, (inverse[pick],), features[pick], slots[pick], spec)
        return labels, arrays[0], arrays[1]

    return build


def test_orientation_gallery_beats_mean_on_known_case() -> None:
    """Person A looks different from front (0, 0) and back (0, 10); B and C sit at (0, 3) and
    (0, 7), closer to A's looks than A's mean (which lies between 3.5 and 6.5 for any
    front/back share between 35 and 65 %)."""
    n = 40
    s2t = np.tile([-0.5, 0.5], n)  # front, back alternating
    a = np.where(s2t[:, None] < 0, [0.0, 0.0], [0.0, 10.0])
    feats = np.vstack([a, np.tile([0.0, 3.0], (2 * n, 1)), np.tile([0.0, 7.0], (2 * n, 1))])
    ids = np.repeat([1, 2, 3], 2 * n)
    s2t_all = np.tile(s2t, 3)
    builders = {
        kind: gallery_builder(
            GallerySpec(kind=kind, n_bins=2, budget=2 * n), np.random.default_rng(0)
        )
        for kind in ("full", "mean", "orientation")
    }
    table = reid_study(feats, s2t_all, ids, builders, np.random.default_rng(1))
    table = table.set_index("representation")
    # mean: every query of A is closer to B's or C's mean than to A's -> only B, C right
    assert table.loc["mean", "rank1"] == pytest.approx(2 / 3)
    assert table.loc["orientation", "rank1"] == 1.0 and table.loc["full", "rank1"] == 1.0
    assert table.loc["mean", "gallery_size"] == 3
    assert table.loc["orientation", "gallery_size"] == 6
    assert table.loc["full", "gallery_size"] == 3 * 64  # 80 % of 80 features per identity
    assert (table["n_queries"] == 48).all()
