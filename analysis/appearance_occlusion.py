"""Re-ID rank-1 against the covered fraction of the query crops.

A query crop that another person half covers carries part of that person's look: real
re-ID features fail on it far more often (rank-1 of a mean gallery: about 41 % on PETS09-S2L1
crops more than half covered, against about 70 % overall). The occlusion mixing of the
appearance model is fitted so that the synthetic curve has the same fall; this module
computes the curve.
"""

from __future__ import annotations

import numpy as np

from analysis.appearance_lookalike import identity_means
from analysis.reid import split_gallery_query

DEFAULT_EDGES = (0.0, 0.1, 0.3, 0.5, 1.0001)


def rank1_by_cover(
    features: np.ndarray,
    ids: np.ndarray,
    covered: np.ndarray,
    rng: np.random.Generator,
    edges: tuple[float, ...] = DEFAULT_EDGES,
) -> tuple[np.ndarray, np.ndarray]:
    """Mean-gallery rank-1 of queries by covered-fraction bin, 80/20 split per identity.

    Parameters
    ----------
    features : ndarray, shape (n, D)
    ids : ndarray, shape (n,)
    covered : ndarray, shape (n,)
        Covered fraction of each crop in [0, 1].
    rng : numpy.random.Generator
        The split.
    edges : tuple of float
        Bin edges of the covered fraction (``[e_k, e_{k+1})``).

    Returns
    -------
    rank1 : ndarray, shape (n_bins,)
        Fraction of the bin's queries whose nearest gallery mean is their identity's
        (NaN for an empty bin).
    count : ndarray, shape (n_bins,), int
        Queries per bin.
    """
    x = np.asarray(features, dtype=np.float64)
    x = x / np.maximum(np.linalg.norm(x, axis=1, keepdims=True), 1e-12)
    ids = np.asarray(ids).reshape(-1)
    gallery = split_gallery_query(ids, rng)
    labels = np.unique(ids[gallery])
    means = identity_means(x[gallery], ids[gallery])
    q = ~gallery & np.isin(ids, labels)
    d2 = ((x[q][:, None, :] - means[None, :, :]) ** 2).sum(axis=2)
    correct = labels[np.argmin(d2, axis=1)] == ids[q]
    k = np.digitize(np.asarray(covered, dtype=np.float64)[q], edges[1:-1])
    n_bins = len(edges) - 1
    count = np.bincount(k, minlength=n_bins)
    hits = np.bincount(k, correct.astype(np.float64), minlength=n_bins)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, hits / np.maximum(count, 1), np.nan), count
