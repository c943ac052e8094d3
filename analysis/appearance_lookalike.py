"""How close the nearest other identity is: the look-alike statistic of re-ID features.

For identity means ``μ_1 … μ_N`` (the mean unit feature of each identity), the statistic of
identity ``i`` is ``min_{j≠i} ‖μ_i - μ_j‖ / mean_{j<k} ‖μ_j - μ_k‖``: how far the nearest
other person is, relative to a typical pair. Real pedestrians contain look-alikes (people
in similar clothes): on a CNN's features of PETS09-S2L1 the median is about 0.15, while an
isotropic Gaussian draw of the same spread never gets below about 0.33. The median over
identities is the statistic the look-alike prior of the appearance model is fitted to
(:func:`fit_increasing`).

How near the nearest other person is does not say how often a view of one person is taken
for them: that depends on whether a person's own variation points at their look-alikes.
:func:`variation_alignment` is the share of within-identity variance along the direction to
the nearest other identity mean (about ``1 / effective dimension`` if the variation ignores
who the look-alikes are; 0.11 on the colour-histogram features of PETS09-S2L1 against 0.03
in a model without the look-alike sway). The sway of the appearance model is fitted to it.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def identity_means(features: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """Mean unit feature ``(N, D)`` of each identity (in ``np.unique(ids)`` order)."""
    x = np.asarray(features, dtype=np.float64)
    x = x / np.maximum(np.linalg.norm(x, axis=1, keepdims=True), 1e-12)
    labels, inverse = np.unique(np.asarray(ids).reshape(-1), return_inverse=True)
    sums = np.zeros((len(labels), x.shape[1]))
    np.add.at(sums, inverse, x)
    return sums / np.bincount(inverse, minlength=len(labels))[:, None]


def nearest_other_ratio(means: np.ndarray) -> np.ndarray:
    """Per identity ``(N,)``: distance to the nearest other mean / mean pair distance.

    Parameters
    ----------
    means : ndarray, shape (N, D)
        Identity means, N >= 3.
    """
    m = np.asarray(means, dtype=np.float64)
    if len(m) < 3:
        raise ValueError(f"need at least 3 identities, got {len(m)}")
    sq = (m * m).sum(axis=1)
    d = np.sqrt(np.maximum(sq[:, None] + sq[None, :] - 2.0 * m @ m.T, 0.0))
    pairs = d[np.triu_indices(len(m), 1)]
    np.fill_diagonal(d, np.inf)
    return d.min(axis=1) / pairs.mean()


def lookalike_statistic(features: np.ndarray, ids: np.ndarray) -> float:
    """Median :func:`nearest_other_ratio` of the identity means of ``features``."""
    return float(np.median(nearest_other_ratio(identity_means(features, ids))))


def fit_increasing(
    fn: Callable[[float], float], target: float, lo: float, hi: float, n_grid: int = 11
) -> tuple[float, np.ndarray, np.ndarray]:
    """The argument in ``[lo, hi]`` where a (noisily) monotone ``fn`` meets ``target``.

    ``fn`` is evaluated on an even grid; the answer is the linear interpolation at the
    first crossing of ``target`` (the grid end nearest to it when there is none), so a
    decreasing function works as well.

    Returns
    -------
    x : float
    grid, values : ndarray, shape (n_grid,)
        The evaluations.
    """
    grid = np.linspace(lo, hi, n_grid)
    values = np.array([fn(float(g)) for g in grid])
    above = values >= target
    cross = np.flatnonzero(above[1:] != above[:-1])
    if len(cross) == 0:
        return float(grid[int(np.argmin(np.abs(values - target)))]), grid, values
    k = int(cross[0])
    v0, v1 = values[k], values[k + 1]
    t = 0.0 if v1 == v0 else (target - v0) / (v1 - v0)
    return float(grid[k] + t * (grid[k + 1] - grid[k])), grid, values


def variation_alignment(
    features: np.ndarray, ids: np.ndarray, use: np.ndarray | None = None
) -> float:
    """Share of within-identity variance along the direction to the nearest other mean.

    With unit features ``x``, identity means ``μ_i`` and ``e_i`` the unit vector from
    ``μ_i`` to the nearest other mean, the statistic is
    ``Σ ((x - μ_i)·e_i)² / Σ ‖x - μ_i‖²`` over all observations (identity of each
    observation ``i``), or over the observations ``use`` selects (the means are always
    those of all observations).

    Parameters
    ----------
    features : ndarray, shape (n, D)
    ids : ndarray, shape (n,)
        At least 3 identities.
    use : ndarray, shape (n,), bool, optional
        Observations whose deviations enter the sums (default all).

    Returns
    -------
    float
        In [0, 1]; 1 / D for isotropic variation.
    """
    x = np.asarray(features, dtype=np.float64)
    x = x / np.maximum(np.linalg.norm(x, axis=1, keepdims=True), 1e-12)
    _, inverse = np.unique(np.asarray(ids).reshape(-1), return_inverse=True)
    means = identity_means(x, ids)
    if len(means) < 3:
        raise ValueError(f"need at least 3 identities, got {len(means)}")
    sq = (means * means).sum(axis=1)
    d = np.sqrt(np.maximum(sq[:, None] + sq[None, :] - 2.0 * means @ means.T, 0.0))
    np.fill_diagonal(d, np.inf)
    nearest = d.argmin(axis=1)
    e = (means[nearest] - means) / np.maximum(d.min(axis=1), 1e-12)[:, None]
    keep = np.ones(len(x), bool) if use is None else np.asarray(use, bool).reshape(-1)
    dev = x[keep] - means[inverse[keep]]
    along = np.einsum("nd,nd->n", dev, e[inverse[keep]])
    return float((along**2).sum() / max(float((dev**2).sum()), 1e-300))
