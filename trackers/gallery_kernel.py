"""Compiled part of :func:`trackers.gallery.cross_distance` for bin-wise galleries: the sum
of squared differences over the bins both galleries hold, for every pair of tracks.

Every sum is formed exactly as NumPy forms ``x.sum(-1)`` over a contiguous row (its
pairwise summation: eight interleaved partial sums for 8 to 128 terms, halves above that,
a plain loop below 8), so the compiled distances equal, bit for bit, the NumPy expression
they replace (``tests/trackers/test_gallery_kernel.py`` checks that against the NumPy
formulation). Compiled with Numba; ``NUMBA_DISABLE_JIT=1`` runs the same code uncompiled.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _block(x: np.ndarray, s: int, n: int) -> float:
    """``x[s:s + n].sum()`` for ``n <= 128`` in NumPy's order (float64)."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += x[s + i]
        return res
    r0, r1, r2, r3 = x[s], x[s + 1], x[s + 2], x[s + 3]
    r4, r5, r6, r7 = x[s + 4], x[s + 5], x[s + 6], x[s + 7]
    i = 8
    m = n - n % 8
    while i < m:
        r0 += x[s + i]
        r1 += x[s + i + 1]
        r2 += x[s + i + 2]
        r3 += x[s + i + 3]
        r4 += x[s + i + 4]
        r5 += x[s + i + 5]
        r6 += x[s + i + 6]
        r7 += x[s + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += x[s + i]
        i += 1
    return res


@njit(cache=True)
def _pairwise(x: np.ndarray, start: int, n: int) -> float:
    """``x[start:start + n].sum()`` in NumPy's pairwise order (float64): blocks of at most
    128 terms, longer runs split in two halves (the first a multiple of 8) and added.

    Written with an explicit stack: Numba's cache cannot reload a recursive function (the
    reloaded code crashes).
    """
    if n <= 128:
        return _block(x, start, n)
    frames = np.empty((128, 3), np.int64)  # (start, length, halves pushed) per frame
    values = np.empty(128)
    top, held = 0, 0
    frames[0, 0], frames[0, 1], frames[0, 2] = start, n, 0
    while top >= 0:
        s, m, pushed = frames[top, 0], frames[top, 1], frames[top, 2]
        if m <= 128:
            values[held] = _block(x, s, m)
            held += 1
            top -= 1
        elif pushed:
            held -= 1
            values[held - 1] = values[held - 1] + values[held]  # first half + second half
            top -= 1
        else:
            half = m // 2
            half -= half % 8
            frames[top, 2] = 1
            frames[top + 1, 0], frames[top + 1, 1], frames[top + 1, 2] = s + half, m - half, 0
            frames[top + 2, 0], frames[top + 2, 1], frames[top + 2, 2] = s, half, 0
            top += 2
    return values[0]


@njit(cache=True)
def shared_bin_sq(
    a: np.ndarray, ha: np.ndarray, b: np.ndarray, hb: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Per pair of tracks, the squared distance summed over the bins both hold.

    Parameters
    ----------
    a, b : ndarray, shape (ka, L, D), (kb, L, D), float64
        Bin means.
    ha, hb : ndarray, shape (ka, L), (kb, L), bool
        Which bins are non-empty.

    Returns
    -------
    sum_sq : ndarray, shape (ka, kb), float64
        ``Σ_l ‖a_il - b_jl‖²`` over the bins ``l`` both hold (the per-bin terms summed
        over all ``L`` bins, zero where not shared, as ``per_bin.sum(-1)``).
    n_shared : ndarray, shape (ka, kb), int64
        How many bins both hold.
    """
    ka, L, D = a.shape
    kb = b.shape[0]
    sum_sq = np.zeros((ka, kb))
    n_shared = np.zeros((ka, kb), np.int64)
    sq = np.empty(D)
    per_bin = np.empty(L)
    for i in range(ka):
        for j in range(kb):
            n = 0
            for s in range(L):
                if ha[i, s] and hb[j, s]:
                    for d in range(D):
                        diff = a[i, s, d] - b[j, s, d]
                        sq[d] = diff * diff
                    per_bin[s] = _pairwise(sq, 0, D)
                    n += 1
                else:
                    per_bin[s] = 0.0
            n_shared[i, j] = n
            sum_sq[i, j] = _pairwise(per_bin, 0, L)
    return sum_sq, n_shared
