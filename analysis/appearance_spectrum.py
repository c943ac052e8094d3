"""Effective dimensions of the appearance components (used by :mod:`.appearance_fit`).

How many directions a component spans is its covariance's participation ratio
``PR = (tr Σ)² / tr Σ²``. Two groups are measured, as the model draws them:

- the **look** of a person: identity plus orientation, ``Σ_look = Σ_id + ρ̄·Σ_ori``
  (``ρ̄`` the mean of the orientation kernel's diagonal). ``tr Σ²`` cannot be read off an
  estimated covariance (its estimation noise adds to it), but the product of two
  *independent* unbiased estimates has the right expectation: ``E[tr(Σ̂_A Σ̂_B)] = tr Σ²``.
  So the identities are split at random into two halves, each half's component covariances
  are estimated by the matrix moment equations of :mod:`.appearance_moments` (with its own
  mean and finite-sample correction), and the traces of their products are averaged over
  several splits;
- its **variation**: drift plus white noise. The difference ``d = y_a - y_b`` of two
  observations of one person long apart in time (drift decorrelated) and seen from nearly
  the same orientation holds only variation, with covariance ``2 Σ_var``; for differences
  ``d, d'`` of two other persons ``E[(d·d')²] = tr (2 Σ_var)²`` and
  ``E[‖d‖² ‖d'‖²] = (tr 2 Σ_var)²``, whose ratio is the participation ratio. (The moment
  equations would also give ``Σ_drift + Σ_white``, but with unit-norm features the common
  scale ``1 / ‖x‖`` couples the lagged products through the persistent drift, which biases
  that split; the differences see only the marginal covariance.)

The model draws these vectors from power-law spectra *before* normalising features to unit
length; normalisation shrinks the long draws most, which spreads a covariance over more
dimensions. :func:`unnormalised_dims` inverts that by Monte Carlo.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from analysis.appearance_moments import component_covariances, make_blocks

MAX_PER_IDENTITY = 120
"""Observations (look) or difference pairs (variation) per identity in the estimates."""

_MAX_EXPONENT = 40.0


def power_law(dim: int, exponent: float) -> np.ndarray:
    """The model's spectrum: eigenvalues ``(dim,)`` ``∝ k^(-exponent)``, summing to 1."""
    lam = np.arange(1, dim + 1, dtype=np.float64) ** (-float(exponent))
    return lam / lam.sum()


def participation(eigenvalues: np.ndarray) -> float:
    """Participation ratio ``(Σ λ)² / Σ λ²`` of eigenvalues (or variances) ``(D,)``."""
    lam = np.asarray(eigenvalues, dtype=np.float64)
    return float(lam.sum() ** 2 / (lam * lam).sum())


def _thin(inverse: np.ndarray, keep_ids: np.ndarray, cap: int) -> np.ndarray:
    """Rows of the identities ``keep_ids``, at most ``cap`` per identity, evenly spread."""
    rows = []
    for i in keep_ids:
        m = np.flatnonzero(inverse == i)
        rows.append(m[np.linspace(0, len(m) - 1, min(len(m), cap)).astype(np.int64)])
    return np.concatenate(rows)


def split_half_look_square(
    x: np.ndarray,
    inverse: np.ndarray,
    times: np.ndarray,
    hats: np.ndarray,
    ell: float,
    rng: np.random.Generator,
    n_splits: int = 4,
) -> float:
    """Unbiased ``tr Σ_look²`` by split halves of the identities.

    Parameters
    ----------
    x : ndarray, shape (n, D)
        Unit features.
    inverse : ndarray, shape (n,)
        Identity index ``0 .. N-1`` of each row (N >= 6).
    times : ndarray, shape (n,)
        Observation times, s.
    hats : ndarray, shape (n, L)
        Orientation hat weights.
    ell : float
        Drift correlation time, s.
    rng : numpy.random.Generator
        Draws the splits.
    n_splits : int
        Splits averaged.
    """
    n_ids = int(inverse.max()) + 1
    if n_ids < 6:
        raise ValueError(f"the spectrum estimate needs at least 6 identities, got {n_ids}")
    rho_bar = float(np.mean((hats * hats).sum(axis=1)))
    acc = 0.0
    for _ in range(n_splits):
        order = rng.permutation(n_ids)
        looks = []
        for part in (order[: n_ids // 2], order[n_ids // 2 :]):
            rows = _thin(inverse, np.sort(part), MAX_PER_IDENTITY)
            inv = np.unique(inverse[rows], return_inverse=True)[1]
            cov = component_covariances(make_blocks(x[rows], inv, times[rows], hats[rows]), ell)
            looks.append(cov[0] + rho_bar * cov[1])
        acc += float((looks[0] * looks[1]).sum())
    return acc / n_splits


def variation_differences(
    x: np.ndarray,
    inverse: np.ndarray,
    times: np.ndarray,
    u: np.ndarray,
    min_lag: float,
    max_du: float,
    rng: np.random.Generator,
    per_identity: int = MAX_PER_IDENTITY,
) -> list[np.ndarray]:
    """Per identity, differences ``(k, D)`` of pairs at least ``min_lag`` s apart in time
    and at most ``max_du`` apart in orientation (at most ``per_identity`` random pairs)."""
    out = []
    for i in range(int(inverse.max()) + 1):
        m = np.flatnonzero(inverse == i)
        a, b = np.triu_indices(len(m), k=1)
        near = np.abs(u[m][a] - u[m][b]) <= max_du
        ok = near & (np.abs(times[m][a] - times[m][b]) >= min_lag)
        a, b = a[ok], b[ok]
        if len(a) == 0:
            continue
        pick = rng.choice(len(a), size=min(len(a), per_identity), replace=False)
        out.append(x[m[a[pick]]] - x[m[b[pick]]])
    return out


def difference_ratio(diffs: list[np.ndarray]) -> float:
    """Participation ratio of the covariance of differences from independent groups.

    ``Σ_{i<j} Σ ‖d‖²‖d'‖² / Σ_{i<j} Σ (d·d')²`` over differences ``d, d'`` of distinct
    groups ``i, j`` (NaN with fewer than two groups).
    """
    num = den = 0.0
    sq = [(d * d).sum(axis=1) for d in diffs]
    for i in range(len(diffs)):
        for j in range(i + 1, len(diffs)):
            g = diffs[i] @ diffs[j].T
            den += float((g * g).sum())
            num += float(sq[i].sum() * sq[j].sum())
    return num / den if den > 0 else float("nan")


def _cov_ratio(d: np.ndarray) -> float:
    """Participation ratio of the covariance of the rows of ``d`` ``(n, D)`` (mean zero)."""
    small = d.T @ d if d.shape[0] > d.shape[1] else d @ d.T
    return float(np.trace(small) ** 2 / (small * small).sum())


def unnormalised_dims(
    unit_dims: tuple[float, float],
    variances: tuple[float, float],
    dim: int,
    rng: np.random.Generator,
    n_draws: int = 4000,
    sweeps: int = 3,
) -> tuple[float, float]:
    """Raw power-law participation ratios whose unit-normalised features have ``unit_dims``.

    A person's two observations are ``x = m + a + b`` and ``x' = m + a + b'`` with
    ``‖m‖ = 1``, a shared look ``a ~ N(0, v_a Λ_a)`` and independent variations
    ``b, b' ~ N(0, v_b Λ_b)``, normalised to unit length. The look ratio is that of the
    cross-covariance of the two normalised observations (what the moment equations measure
    at long lags: it also carries the mean direction ``m`` through the fluctuating norms),
    the variation ratio that of the covariance of their difference (which also carries
    ``m + a`` times the difference of the inverse norms, as measured differences do). The
    two exponents are solved for in turn, with common random numbers so that the map is
    smooth.

    Parameters
    ----------
    unit_dims : tuple of float
        Measured ratios of the look and variation groups (of unit-norm features).
    variances : tuple of float
        ``v_a, v_b`` relative to ``‖m‖² = 1``.
    dim : int
        Feature dimension.
    rng : numpy.random.Generator
    n_draws : int
        Monte Carlo draws (observation pairs).
    sweeps : int
        Alternating solves.

    Returns
    -------
    tuple of float
        The raw ratios (``dim`` when even an isotropic spectrum is not spread enough).
    """
    ga, gb, gc = rng.standard_normal((3, n_draws, dim))
    m = rng.standard_normal(dim)
    m /= np.linalg.norm(m)

    def unit_ratio(k: int, pa: float, pb: float) -> float:
        a = np.sqrt(variances[0] * power_law(dim, pa)) * ga
        sb = np.sqrt(variances[1] * power_law(dim, pb))
        x, y = m + a + sb * gb, m + a + sb * gc
        x /= np.linalg.norm(x, axis=1, keepdims=True)
        y /= np.linalg.norm(y, axis=1, keepdims=True)
        if k == 1:
            return _cov_ratio(x - y)
        cross = (x - x.mean(axis=0)).T @ (y - y.mean(axis=0))
        cross = 0.5 * (cross + cross.T)
        return float(np.trace(cross) ** 2 / (cross * cross).sum())

    p = [0.0, 0.0]
    for _ in range(sweeps):
        for k in (0, 1):

            def gap(e: float, k: int = k) -> float:
                q = list(p)
                q[k] = e
                return unit_ratio(k, *q) - unit_dims[k]

            if gap(0.0) <= 0:
                p[k] = 0.0
            elif gap(_MAX_EXPONENT) >= 0:
                p[k] = _MAX_EXPONENT
            else:
                p[k] = brentq(gap, 0.0, _MAX_EXPONENT, xtol=1e-3)
    return participation(power_law(dim, p[0])), participation(power_law(dim, p[1]))
