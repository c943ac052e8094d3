"""The compiled bin-wise gallery distance equals its NumPy formulation bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from trackers.gallery import cross_distance
from trackers.gallery_kernel import shared_bin_sq


def _numpy_shared_bin_sq(
    a: np.ndarray, ha: np.ndarray, b: np.ndarray, hb: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The NumPy expression the kernel replaces: per bin, the block of tracks holding it
    on both sides, ``((a - b) ** 2).sum(-1)``, then the sum over bins."""
    ka, L, _ = a.shape
    per_bin = np.zeros((ka, b.shape[0], L))
    for s in range(L):
        ia, jb = np.flatnonzero(ha[:, s]), np.flatnonzero(hb[:, s])
        if len(ia) and len(jb):
            diff = a[ia, s][:, None, :] - b[jb, s][None, :, :]
            np.multiply(diff, diff, out=diff)
            per_bin[ia[:, None], jb[None, :], s] = diff.sum(-1)
    return per_bin.sum(-1), (ha[:, None, :] & hb[None, :, :]).sum(-1)


def _galleries(rng: np.random.Generator, k: int, L: int, D: int) -> tuple[np.ndarray, ...]:
    bins = rng.normal(size=(k, L, D)).astype(np.float32)
    counts = rng.integers(0, 4, (k, L)) * (rng.random((k, L)) < 0.6)
    counts[0] = 0  # a track with no bin at all
    return bins, counts


@pytest.mark.parametrize(
    ("L", "D"), [(1, 5), (6, 8), (6, 32), (8, 64), (10, 128), (3, 300), (2, 1001)]
)
def test_shared_bin_sums_equal_numpy_bit_for_bit(L: int, D: int) -> None:
    rng = np.random.default_rng(L * 1000 + D)
    ba, ca = _galleries(rng, 17, L, D)
    bb, cb = _galleries(rng, 23, L, D)
    a, b = ba.astype(np.float64), bb.astype(np.float64)
    got = shared_bin_sq(a, ca > 0, b, cb > 0)
    ref = _numpy_shared_bin_sq(a, ca > 0, b, cb > 0)
    np.testing.assert_array_equal(got[0], ref[0])  # exact: same summation order
    np.testing.assert_array_equal(got[1], ref[1])
    assert got[0].dtype == np.float64 and got[1].dtype == np.int64


def test_cross_distance_rule_on_a_hand_built_pair() -> None:
    """Two bins shared of three: d = sqrt(3 / 2 · (1 + 4)); no bin shared: the distance of
    the count-weighted means, times sqrt(3); an empty gallery: inf."""
    a = np.zeros((1, 3, 2), np.float32)
    b = np.zeros((3, 3, 2), np.float32)
    a[0, 0], a[0, 1], a[0, 2] = (1, 0), (0, 2), (5, 5)
    b[0, 0], b[0, 1] = (0, 0), (0, 0)
    b[1, 2] = (1, 1)
    ca = np.array([[1, 1, 0]])
    cb = np.array([[2, 1, 0], [0, 0, 3], [0, 0, 0]])
    d = cross_distance(a, ca, b, cb, "orientation")
    mean_a = np.array([0.5, 1.0])  # (1, 0) and (0, 2), one feature each
    assert d[0, 0] == pytest.approx(np.sqrt(3 / 2 * 5.0), rel=1e-12)
    assert d[0, 1] == pytest.approx(np.sqrt(3) * np.linalg.norm(mean_a - [1, 1]), rel=1e-12)
    assert d[0, 2] == np.inf
