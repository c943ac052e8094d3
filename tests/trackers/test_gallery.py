"""Galleries: running means, binning, distances and the cross-sensor rule."""

from __future__ import annotations

import numpy as np
import pytest

from trackers.gallery import (
    Gallery,
    GallerySpec,
    cross_distance,
    empty_arrays,
    gallery_add,
    kmeans_edges,
    min_bin_distance,
)


def _unit(v: np.ndarray) -> np.ndarray:
    return (v / np.linalg.norm(v, axis=-1, keepdims=True)).astype(np.float32)


def test_mean_gallery_is_running_mean() -> None:
    rng = np.random.default_rng(0)
    f = _unit(rng.normal(size=(9, 16)))
    g = Gallery(GallerySpec(kind="mean"), 16)
    g.add(f[:4])
    g.add(f[4:])
    np.testing.assert_allclose(g.bins[0], f.mean(0), atol=1e-6)
    assert g.counts.tolist() == [9]
    np.testing.assert_allclose(g.mean, f.mean(0), atol=1e-6)


def test_orientation_gallery_bins_by_s2t_and_skips_undefined() -> None:
    spec = GallerySpec(kind="orientation", edges=(-1.0, 0.0, 1.0))
    rng = np.random.default_rng(1)
    f = _unit(rng.normal(size=(5, 8)))
    g = Gallery(spec, 8)
    g.add(f, np.array([-0.5, 0.5, 0.7, np.nan, -3.0]))
    assert g.counts.tolist() == [2, 2]
    np.testing.assert_allclose(g.bins[0], f[[0, 4]].mean(0), atol=1e-6)
    np.testing.assert_allclose(g.bins[1], f[[1, 2]].mean(0), atol=1e-6)
    np.testing.assert_allclose(g.mean, f.mean(0), atol=1e-6)  # the undefined one too


def test_full_gallery_ring_buffer_keeps_last_budget() -> None:
    spec = GallerySpec(kind="full", budget=3)
    f = np.eye(5, dtype=np.float32)
    g = Gallery(spec, 5)
    g.add(f)
    kept = {tuple(row) for row in g.bins.tolist()}
    assert kept == {tuple(r) for r in f[2:].tolist()}
    assert g.counts.tolist() == [1, 1, 1]


def test_random_gallery_is_seeded() -> None:
    spec = GallerySpec(kind="random", n_bins=2)
    f = _unit(np.random.default_rng(2).normal(size=(40, 4)))
    a = Gallery(spec, 4, np.random.default_rng(7))
    b = Gallery(spec, 4, np.random.default_rng(7))
    a.add(f)
    b.add(f)
    np.testing.assert_array_equal(a.bins, b.bins)
    assert a.counts.sum() == 40 and (a.counts > 5).all()


def test_batched_add_with_repeats_equals_means() -> None:
    spec = GallerySpec(kind="orientation", edges=(-1.0, 0.0, 1.0))
    arrays = empty_arrays((2, 3), spec, 4)
    rng = np.random.default_rng(3)
    f = rng.normal(size=(6, 4)).astype(np.float32)
    idx = (np.array([0, 0, 1, 0, 1, 1]), np.array([2, 2, 0, 2, 0, 1]))
    slots = np.array([1, 1, 0, 0, 0, -1])
    gallery_add(arrays, idx, f, slots, spec)
    bins, counts, mean, n_mean = arrays
    np.testing.assert_allclose(bins[0, 2, 1], f[[0, 1]].mean(0), atol=1e-6)
    np.testing.assert_allclose(bins[0, 2, 0], f[3], atol=1e-6)
    np.testing.assert_allclose(bins[1, 0, 0], f[[2, 4]].mean(0), atol=1e-6)
    assert counts[1, 1].tolist() == [0, 0] and n_mean[1, 1] == 1
    np.testing.assert_allclose(mean[0, 2], f[[0, 1, 3]].mean(0), atol=1e-6)


def test_min_bin_distance_brute_force() -> None:
    rng = np.random.default_rng(4)
    spec = GallerySpec(kind="orientation", edges=(-1.0, 0.0, 1.0, 2.0))
    arrays = empty_arrays((3,), spec, 6)
    f = _unit(rng.normal(size=(7, 6)))
    gallery_add(
        arrays, (np.array([0, 0, 1, 1, 2, 2, 2]),), f, np.array([0, 2, 1, 1, -1, -1, -1]), spec
    )
    q = _unit(rng.normal(size=(4, 6)))
    d = min_bin_distance(arrays, q)
    bins, counts, mean, _ = arrays
    for t in range(3):
        for j in range(4):
            filled = np.flatnonzero(counts[t])
            ref = (
                np.linalg.norm(bins[t, filled] - q[j], axis=1).min()
                if len(filled)
                else np.linalg.norm(mean[t] - q[j])
            )
            assert d[t, j] == pytest.approx(ref, abs=1e-5)
    empty = empty_arrays((1,), spec, 6)
    assert np.isinf(min_bin_distance(empty, q)).all()


def test_cross_distance_shared_bin_rule_hand_values() -> None:
    # Two bins, D = 2. a has both bins, b only bin 0 → compared on bin 0, rescaled to L = 2.
    bins_a = np.array([[[1.0, 0.0], [0.0, 1.0]]], np.float32)
    counts_a = np.array([[1, 3]])
    bins_b = np.array([[[0.0, 0.0], [5.0, 5.0]]], np.float32)
    counts_b = np.array([[2, 0]])
    d = cross_distance(bins_a, counts_a, bins_b, counts_b, "orientation")
    assert d[0, 0] == pytest.approx(np.sqrt(2 * 1.0))
    # No shared bin (L = 3): compare count-weighted means on the same scale, sqrt(L)·‖Δ‖.
    counts_b2 = np.array([[0, 0]])
    bins_p = np.array([[[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]], np.float32)
    counts_p = np.array([[1, 3, 0]])
    bins_c = np.array([[[0.0, 0.0], [0.0, 0.0], [9.0, 9.0]]], np.float32)
    counts_c = np.array([[0, 0, 4]])
    d2 = cross_distance(bins_p, counts_p, bins_c, counts_c, "orientation")
    mean_p = (1 * np.array([1.0, 0.0]) + 3 * np.array([0.0, 1.0])) / 4
    assert d2[0, 0] == pytest.approx(np.sqrt(3) * np.linalg.norm(mean_p - [9.0, 9.0]))
    assert np.isinf(cross_distance(bins_a, counts_a, bins_b, counts_b2, "orientation"))[0, 0]


def test_cross_distance_full_is_nearest_pair_and_symmetric() -> None:
    rng = np.random.default_rng(5)
    a, b = (
        rng.normal(size=(2, 3, 4)).astype(np.float32),
        rng.normal(size=(3, 3, 4)).astype(np.float32),
    )
    ca, cb = np.array([[1, 1, 0], [1, 0, 0]]), np.array([[1, 1, 1], [0, 1, 0], [1, 0, 1]])
    d = cross_distance(a, ca, b, cb, "full")
    for i in range(2):
        for k in range(3):
            ref = min(
                np.linalg.norm(a[i, p] - b[k, q])
                for p in np.flatnonzero(ca[i])
                for q in np.flatnonzero(cb[k])
            )
            assert d[i, k] == pytest.approx(ref, abs=1e-5)
    np.testing.assert_allclose(cross_distance(b, cb, a, ca, "full"), d.T, atol=1e-6)
    with pytest.raises(ValueError):
        cross_distance(a, ca, b[:, :2], cb[:, :2], "full")


def test_kmeans_edges_split_clusters_and_are_seeded() -> None:
    rng = np.random.default_rng(6)
    values = np.concatenate(
        [rng.normal(-0.8, 0.05, 50), rng.normal(0.0, 0.05, 50), rng.normal(0.9, 0.05, 50), [np.nan]]
    )
    edges = kmeans_edges(values, 3, np.random.default_rng(0))
    assert len(edges) == 4 and np.all(np.diff(edges) > 0)
    assert -0.8 < edges[1] < 0.0 < edges[2] < 0.9
    np.testing.assert_array_equal(edges, kmeans_edges(values, 3, np.random.default_rng(0)))
    spec = GallerySpec(kind="orientation", edges=tuple(edges))
    assert spec.slots == 3
    with pytest.raises(ValueError):
        kmeans_edges(np.array([0.1, 0.1, 0.1]), 3, np.random.default_rng(0))


def test_spec_validation() -> None:
    with pytest.raises(ValueError):
        GallerySpec(kind="nope")
    with pytest.raises(ValueError):
        GallerySpec(edges=(0.0, 0.0))
    assert GallerySpec(kind="mean").slots == 1
    assert GallerySpec(kind="full", budget=7).slots == 7
