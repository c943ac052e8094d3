"""The block-wise orientation distance equals the dense formula bit for bit.

:func:`trackers.gallery.cross_distance` computes per-bin squared distances only where both
galleries hold the bin; the run outputs depend on every bit of it (association thresholds,
Hungarian ties), so it is checked against the dense ``(ka, kb, L, D)`` formula it replaced.
"""

from __future__ import annotations

import numpy as np
import pytest

from trackers.gallery import cross_distance


def dense_reference(
    bins_a: np.ndarray, counts_a: np.ndarray, bins_b: np.ndarray, counts_b: np.ndarray
) -> np.ndarray:
    """RMS over shared bins (rescaled to L), weighted-mean distance without a shared bin,
    inf for an empty gallery: every (track, track, bin) difference formed."""
    ha, hb = counts_a > 0, counts_b > 0
    L = bins_a.shape[1]
    a, b = bins_a.astype(np.float64), bins_b.astype(np.float64)
    both = ha[:, None, :] & hb[None, :, :]
    per_bin = ((a[:, None] - b[None]) ** 2).sum(-1)
    n_shared = both.sum(-1)
    sum_sq = np.where(both, per_bin, 0.0).sum(-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.sqrt(L * sum_sq / n_shared)
    ma = (a * counts_a[..., None]).sum(-2) / np.maximum(counts_a.sum(-1), 1)[:, None]
    mb = (b * counts_b[..., None]).sum(-2) / np.maximum(counts_b.sum(-1), 1)[:, None]
    fallback = np.sqrt(L * ((ma[:, None] - mb[None]) ** 2).sum(-1))
    d = np.where(n_shared > 0, d, fallback)
    empty = (~ha.any(-1))[:, None] | (~hb.any(-1))[None, :]
    return np.where(empty, np.inf, d)


@pytest.mark.parametrize("fill", [0.0, 0.2, 0.6, 1.0])
def test_blockwise_distance_is_bit_identical_to_dense(fill: float) -> None:
    rng = np.random.default_rng(int(fill * 10))
    for _ in range(40):
        ka, kb = int(rng.integers(0, 12)), int(rng.integers(0, 25))
        L, D = int(rng.integers(1, 8)), int(rng.integers(1, 160))
        ca = (rng.random((ka, L)) < fill) * rng.integers(1, 9, (ka, L))
        cb = (rng.random((kb, L)) < fill) * rng.integers(1, 9, (kb, L))
        ba = rng.standard_normal((ka, L, D)).astype(np.float32)
        bb = rng.standard_normal((kb, L, D)).astype(np.float32)
        for kind in ("orientation", "mean"):
            got = cross_distance(ba, ca, bb, cb, kind)
            ref = dense_reference(ba, ca, bb, cb)
            assert got.shape == (ka, kb)
            assert got.tobytes() == ref.tobytes()


def test_no_shared_bin_uses_the_weighted_means() -> None:
    # a holds bin 0 only, b bin 1 only: sqrt(L) * |mean_a - mean_b| = sqrt(2) * |(1,0)-(0,3)|
    ba = np.array([[[1.0, 0.0], [7.0, 7.0]]], np.float32)
    bb = np.array([[[5.0, 5.0], [0.0, 3.0]]], np.float32)
    d = cross_distance(ba, np.array([[2, 0]]), bb, np.array([[0, 1]]), "orientation")
    assert d[0, 0] == pytest.approx(np.sqrt(2.0) * np.sqrt(10.0))
