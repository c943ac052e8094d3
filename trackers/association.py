"""Cross-sensor association mathematics (pure functions; the node protocol lives in simnet)."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment


def gallery_distance(
    a_bins: np.ndarray, a_counts: np.ndarray, b_bins: np.ndarray, b_counts: np.ndarray
) -> np.ndarray:
    """Distance between every pair of galleries of two sensors.

    For each pair the distance is the mean Euclidean distance over the bins both
    galleries hold (count > 0). Where they share no bin, the count-weighted mean
    features of the two galleries are compared instead; a gallery with no feature at
    all is at distance ``inf`` from everything.

    Parameters
    ----------
    a_bins : ndarray, shape (ka, L, D)
    a_counts : ndarray, shape (ka, L)
    b_bins : ndarray, shape (kb, L, D)
    b_counts : ndarray, shape (kb, L)

    Returns
    -------
    ndarray, shape (ka, kb)
    """
    a_bins = np.asarray(a_bins, np.float64)
    b_bins = np.asarray(b_bins, np.float64)
    ka, kb = len(a_bins), len(b_bins)
    if ka == 0 or kb == 0:
        return np.zeros((ka, kb))
    a_has, b_has = np.asarray(a_counts) > 0, np.asarray(b_counts) > 0
    # (ka, kb, L) per-bin distances via |a|^2 + |b|^2 - 2ab
    aa = np.einsum("ild,ild->il", a_bins, a_bins)
    bb = np.einsum("jld,jld->jl", b_bins, b_bins)
    ab = np.einsum("ild,jld->ijl", a_bins, b_bins)
    per_bin = np.sqrt(np.maximum(aa[:, None, :] + bb[None, :, :] - 2 * ab, 0.0))
    shared = a_has[:, None, :] & b_has[None, :, :]
    n_shared = shared.sum(-1)
    dist = np.where(shared, per_bin, 0.0).sum(-1) / np.maximum(n_shared, 1)
    a_mean = _weighted_mean(a_bins, np.asarray(a_counts, np.float64))
    b_mean = _weighted_mean(b_bins, np.asarray(b_counts, np.float64))
    fallback = np.linalg.norm(a_mean[:, None, :] - b_mean[None, :, :], axis=-1)
    dist = np.where(n_shared > 0, dist, fallback)
    empty = (~a_has.any(-1))[:, None] | (~b_has.any(-1))[None, :]
    return np.where(empty, np.inf, dist)


def _weighted_mean(bins: np.ndarray, counts: np.ndarray) -> np.ndarray:
    total = counts.sum(-1, keepdims=True)
    return np.einsum("kl,kld->kd", counts, bins) / np.maximum(total, 1.0)


def match(distance: np.ndarray, threshold: float) -> tuple[np.ndarray, np.ndarray]:
    """Maximum-weight one-to-one matching on the paper's score ``exp(-γ d)``.

    Maximising a sum of ``exp(-γ d)`` is not the same as minimising a sum of ``d``;
    for the one-to-one assignment we use the affinity itself with γ = 1 and then drop
    pairs whose distance exceeds ``threshold``.

    Parameters
    ----------
    distance : ndarray, shape (a, b)
        Pairwise distances (``inf`` = impossible).
    threshold : float
        Largest distance kept.

    Returns
    -------
    rows, cols : ndarray of int64
        Matched index pairs, sorted by row.
    """
    if distance.size == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    affinity = np.exp(-np.where(np.isfinite(distance), distance, 1e6))
    rows, cols = linear_sum_assignment(affinity, maximize=True)
    keep = distance[rows, cols] <= threshold
    return rows[keep].astype(np.int64), cols[keep].astype(np.int64)
