"""The shared track pool and the hypotheses' slot tables of the RBPF."""

from __future__ import annotations

import numpy as np
import pytest

from trackers.gallery import GallerySpec, empty_arrays, gallery_add, running_mean_rows
from trackers.particles import ParticleTracks, TrackPool


@pytest.mark.parametrize("kind", ["orientation", "mean", "full", "random"])
def test_pool_galleries_equal_gallery_add(kind: str) -> None:
    spec = GallerySpec(kind=kind, n_bins=3, budget=2)
    rng = np.random.default_rng(0)
    pool = TrackPool.empty(spec, 8, capacity=2)  # grows while filling
    rows = slice(pool.reserve(4), pool.n)
    pool.new_tracks(rows, np.zeros((4, 6)), np.zeros((4, 6, 6)), np.arange(4))
    ref = empty_arrays((4,), spec, 8)
    for _ in range(5):
        f = rng.normal(size=(4, 8)).astype(np.float32)
        bin_of = spec.assign(rng.uniform(-1.5, 1.5, 4), np.random.default_rng(1))
        bin_of[rng.random(4) < 0.3] = -1 if kind != "full" else 0
        pool.add_features(rows, f, bin_of, spec)
        gallery_add(ref, (np.arange(4),), f, bin_of, spec, unique=True)
    bins, counts, mean, n_mean = ref
    np.testing.assert_array_equal(pool.gal[rows, :-1], bins)
    np.testing.assert_array_equal(pool.gal_n[rows, :-1], counts)
    np.testing.assert_array_equal(pool.gal[rows, -1], mean)
    np.testing.assert_array_equal(pool.gal_n[rows, -1], n_mean)
    sq = np.where(counts > 0, (bins * bins).sum(-1), np.inf).astype(np.float32)
    np.testing.assert_array_equal(pool.bin_sq[rows], sq)
    assert pool.capacity >= 4 and pool.n == 4


def test_running_mean_rows_is_the_mean() -> None:
    rng = np.random.default_rng(2)
    means, counts = np.zeros((3, 4), np.float32), np.zeros(3, np.int64)
    f = rng.normal(size=(6, 4)).astype(np.float32)
    for k in range(0, 6, 2):
        running_mean_rows(means, counts, np.array([0, 2]), f[k : k + 2])
    np.testing.assert_allclose(means[0], f[0::2].mean(0), atol=1e-6)
    np.testing.assert_allclose(means[2], f[1::2].mean(0), atol=1e-6)
    assert counts.tolist() == [3, 0, 3] and (means[1] == 0).all()


def test_take_shares_the_pool_and_compact_renumbers_rows() -> None:
    spec = GallerySpec(kind="mean")
    state = ParticleTracks.empty(2, 3, spec, 2)
    pool = state.pool
    start = pool.reserve(5)
    pool.new_tracks(
        slice(start, 5), np.arange(30.0).reshape(5, 6), np.zeros((5, 6, 6)), np.arange(5)
    )
    state.ref[:] = [[4, -1, 1], [1, 3, -1]]
    child = state.take(np.array([1, 1, 0]))
    assert child.pool is pool and child.ref.tolist() == [[1, 3, -1], [1, 3, -1], [4, -1, 1]]
    child.compact()  # rows 0 and 2 are held by no slot
    assert pool.n == 3 and child.ref.tolist() == [[0, 1, -1], [0, 1, -1], [2, -1, 0]]
    assert pool.label[:3].tolist() == [1, 3, 4]
    np.testing.assert_array_equal(pool.x[2], np.arange(24.0, 30.0))


def test_free_slots_take_the_lowest_free_ones_and_grow() -> None:
    state = ParticleTracks.empty(2, 3, GallerySpec(), 0)
    state.ref[:] = [[-1, 7, -1], [5, 6, 8]]
    births = np.array([[True, True, False], [False, True, True]])
    h, t = state.free_slots(births)
    assert state.capacity == 6  # hypothesis 1 had no free slot: capacity doubled
    assert h.tolist() == [0, 0, 1, 1] and t.tolist() == [0, 2, 3, 4]
    assert (state.ref[:, 3:] == -1).all()
