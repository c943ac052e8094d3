"""The variance spectrum of synthetic look variation: isotropic, or a power law.

Real re-ID embeddings do not vary equally in all their dimensions: a network trained to tell
people apart spreads identities, poses and lighting over a handful of dominant directions.
How many is measured by the **participation ratio** of a covariance with eigenvalues
``λ_k``::

    PR = (Σ λ_k)² / Σ λ_k²     (1 <= PR <= D; D for an isotropic covariance)

The synthetic appearance model draws every variation vector as ``scales ⊙ z`` with
``z ~ N(0, I)`` and per-coordinate standard deviations ``scales = sqrt(λ)``, ``Σ λ = 1``
(so the expected squared norm stays 1 whatever the spectrum). A power law
``λ_k ∝ k^(-p)`` over ``k = 1 … D`` with the exponent ``p >= 0`` solved for a requested
participation ratio gives a one-parameter family from isotropic (``p = 0``, PR = D) to nearly
one-dimensional variation. Features are compared by Euclidean distance, which is invariant
under rotations, so the spectrum may be laid along the coordinate axes.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

_MAX_EXPONENT = 60.0


def participation_ratio(eigenvalues: np.ndarray) -> float:
    """``(Σ λ)² / Σ λ²`` of non-negative eigenvalues ``(k,)`` (0 if all are zero)."""
    lam = np.asarray(eigenvalues, dtype=np.float64).reshape(-1)
    denom = float((lam * lam).sum())
    return float(lam.sum() ** 2 / denom) if denom > 0 else 0.0


def power_law_spectrum(dim: int, exponent: float) -> np.ndarray:
    """Eigenvalues ``(dim,)`` proportional to ``k^(-exponent)``, ``k = 1 … dim``, summing to 1."""
    lam = np.arange(1, dim + 1, dtype=np.float64) ** (-float(exponent))
    return lam / lam.sum()


def power_law_exponent(dim: int, effective_dim: float) -> float:
    """Exponent ``p`` of the power law over ``dim`` with participation ratio ``effective_dim``.

    Raises
    ------
    ValueError
        If ``effective_dim`` is outside ``(1, dim]`` (exactly ``dim`` gives ``p = 0``).
    """
    if not 1.0 < effective_dim <= dim:
        raise ValueError(f"effective_dim must be in (1, {dim}], got {effective_dim}")
    if effective_dim >= dim:
        return 0.0

    def gap(p: float) -> float:
        return participation_ratio(power_law_spectrum(dim, p)) - effective_dim

    return float(brentq(gap, 0.0, _MAX_EXPONENT, xtol=1e-12))


def look_scales(dim: int, effective_dim: float | None) -> np.ndarray:
    """Per-coordinate standard deviations ``(dim,)`` of a unit-expected-norm variation vector.

    Parameters
    ----------
    dim : int
        Feature dimension D.
    effective_dim : float or None
        Participation ratio of the spectrum; None (or D) is isotropic, ``1 / sqrt(D)`` each.

    Returns
    -------
    ndarray, shape (dim,), float64
        ``sqrt(λ)`` with ``Σ λ = 1``, largest first.
    """
    if effective_dim is None:
        return np.full(dim, 1.0 / np.sqrt(dim))
    return np.sqrt(power_law_spectrum(dim, power_law_exponent(dim, float(effective_dim))))
