"""Cross-sensor association mathematics (pure functions; the node protocol lives in simnet).

Between the tracks of two sensors the paper scores ``A = exp(-γ‖η¹ − η²‖)`` on their
galleries (distances from :func:`trackers.gallery.cross_distance`), solves the
maximum-weight one-to-one matching (Hungarian), and drops pairs under a threshold.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

_IMPOSSIBLE = 1e6  # stands in for an infinite distance inside the assignment


def affinity(distance: np.ndarray, gamma: float = 1.0) -> np.ndarray:
    """The paper's score ``exp(-γ d)``; 0 where ``d`` is infinite."""
    d = np.asarray(distance, np.float64)
    return np.where(np.isfinite(d), np.exp(-gamma * np.where(np.isfinite(d), d, 0.0)), 0.0)


def match(
    distance: np.ndarray, threshold: float, gamma: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    """Maximum-weight one-to-one matching on ``exp(-γ d)``, pairs with ``d > threshold`` dropped.

    Parameters
    ----------
    distance : ndarray, shape (a, b)
        Gallery distances; ``inf`` marks impossible pairs (gated out, empty galleries).
    threshold : float
        Largest distance kept (equivalently, smallest affinity ``exp(-γ·threshold)``).
    gamma : float
        γ of the affinity.

    Returns
    -------
    rows, cols : ndarray of int64
        Matched index pairs, sorted by row; every row and column at most once.
    """
    d = np.asarray(distance, np.float64)
    if d.size == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    # Pairs that cannot be kept are given zero weight, so they never displace a valid one.
    weight = np.where(d <= threshold, affinity(d, gamma), 0.0)
    rows, cols = linear_sum_assignment(weight, maximize=True)
    keep = d[rows, cols] <= threshold
    return rows[keep].astype(np.int64), cols[keep].astype(np.int64)


def time_gate(
    first_a: np.ndarray,
    last_a: np.ndarray,
    first_b: np.ndarray,
    last_b: np.ndarray,
    tolerance: float,
) -> np.ndarray:
    """Pairs of tracks whose lifetimes overlap by more than ``tolerance`` seconds.

    In cameras with non-overlapping views one person cannot be tracked by both at once,
    so such pairs are impossible.

    Returns
    -------
    ndarray, shape (a, b), bool
        True where the pair is ruled out.
    """
    start = np.maximum(np.asarray(first_a)[:, None], np.asarray(first_b)[None, :])
    end = np.minimum(np.asarray(last_a)[:, None], np.asarray(last_b)[None, :])
    return (end - start) > tolerance


def weighted_bin_distance(
    bins_a: np.ndarray,
    counts_a: np.ndarray,
    bins_b: np.ndarray,
    counts_b: np.ndarray,
    prior: float = 2.0,
) -> np.ndarray:
    """Inverse-variance weighted RMS distance between binned galleries of two sensors.

    A bin mean of ``n`` noisy features has noise variance ∝ ``1/n``, so the squared
    distance between two bin means is weighted by ``w_l = n_a n_b / (n_a + n_b)``
    (zero where a bin is empty on either side). The weighted bin distance is shrunk
    towards the distance of the galleries' overall means with a prior weight ``prior``,
    so a pair that shares only sparsely filled bins is judged mostly by its means::

        d² = (Σ_l w_l ‖η^a_l − η^b_l‖² + prior · ‖η̄^a − η̄^b‖²) / (Σ_l w_l + prior)

    With one bin (``mean`` galleries) this is the plain distance of the means.

    Parameters
    ----------
    bins_a : ndarray, shape (ka, L, D)
    counts_a : ndarray, shape (ka, L)
    bins_b : ndarray, shape (kb, L, D)
    counts_b : ndarray, shape (kb, L)
    prior : float
        Weight of the overall-mean distance, in features.

    Returns
    -------
    ndarray, shape (ka, kb)
        ``inf`` where either gallery is empty.
    """
    a = np.asarray(bins_a, np.float64)
    b = np.asarray(bins_b, np.float64)
    ca = np.asarray(counts_a, np.float64)
    cb = np.asarray(counts_b, np.float64)
    if len(a) == 0 or len(b) == 0:
        return np.zeros((len(a), len(b)))
    aa = np.einsum("ild,ild->il", a, a)
    bb = np.einsum("jld,jld->jl", b, b)
    per_bin = np.maximum(aa[:, None] + bb[None] - 2 * np.einsum("ild,jld->ijl", a, b), 0.0)
    w = ca[:, None] * cb[None] / np.maximum(ca[:, None] + cb[None], 1.0)
    ma = np.einsum("kl,kld->kd", ca, a) / np.maximum(ca.sum(-1), 1.0)[:, None]
    mb = np.einsum("kl,kld->kd", cb, b) / np.maximum(cb.sum(-1), 1.0)[:, None]
    mean_sq = np.maximum((ma * ma).sum(-1)[:, None] + (mb * mb).sum(-1)[None] - 2 * ma @ mb.T, 0.0)
    d2 = ((w * per_bin).sum(-1) + prior * mean_sq) / (w.sum(-1) + prior)
    empty = (ca.sum(-1) == 0)[:, None] | (cb.sum(-1) == 0)[None, :]
    return np.where(empty, np.inf, np.sqrt(d2))
