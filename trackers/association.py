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
