"""Temporally correlated look drift: a stationary Gaussian process per identity.

Real re-ID features err in ways that persist: pose, lighting, partial occlusion and the
background behind a person change over seconds, not from frame to frame. The drift of
identity ``i`` is a vector Gaussian process ``n_i(t)`` (D components) with covariance

    E[n_i(t) n_i(t + τ)ᵀ] = exp(-|τ| / ℓ) · Λ

(the exponential, or Ornstein-Uhlenbeck, kernel: correlation ``e^{-1}`` at lag ``ℓ``, the
correlation time; ``Λ`` the spectrum of :mod:`simnet.sensing.spectrum`, ``tr Λ = 1``, so
``E‖n‖² = 1``). It is built from random Fourier features (Rahimi & Recht, 2007)::

    n_i(t) = K^{-1/2} Σ_k (a_ik cos(ω_ik t) + b_ik sin(ω_ik t)),
    a_ik, b_ik ~ N(0, Λ),   ω_ik ~ Cauchy(0, 1/ℓ)   (the kernel's spectral density)

Given the frequencies the process is exactly Gaussian and stationary with covariance
``(1/K) Σ_k cos(ω_ik τ) Λ``; over the draw of the frequencies its expectation is the kernel,
so each identity's correlation function scatters around ``exp(-|τ|/ℓ)`` (by about
``1/sqrt(2K)``) and their average matches it. The coefficients are drawn from a generator the
caller seeds with the identity, so ``n_i(t)`` is a pure function of (seed, identity, time):
any number of cameras agree, and the order of queries does not matter.
"""

from __future__ import annotations

import numpy as np

N_TERMS = 32
"""Fourier terms ``K`` per identity."""

_CHUNK = 256


def draw_drift(
    g: np.random.Generator, scales: np.ndarray, correlation_time: float, n_terms: int = N_TERMS
) -> tuple[np.ndarray, np.ndarray]:
    """Random Fourier coefficients of one identity's drift.

    Parameters
    ----------
    g : numpy.random.Generator
        The identity's own stream.
    scales : ndarray, shape (D,)
        Per-coordinate standard deviations ``sqrt(diag Λ)``.
    correlation_time : float
        ``ℓ``, s (> 0).
    n_terms : int
        ``K``.

    Returns
    -------
    omega : ndarray, shape (K,), float64
        Angular frequencies, rad/s.
    coef : ndarray, shape (2, K, D), float32
        Cosine and sine coefficient vectors, already divided by ``sqrt(K)``.
    """
    if correlation_time <= 0:
        raise ValueError(f"correlation_time must be > 0, got {correlation_time}")
    omega = g.standard_cauchy(n_terms) / float(correlation_time)
    z = g.standard_normal((2, n_terms, len(scales)))
    coef = (z * (np.asarray(scales, dtype=np.float64) / np.sqrt(n_terms))).astype(np.float32)
    return omega, coef


def evaluate_drift(
    omega: np.ndarray, coef: np.ndarray, rows: np.ndarray, time: np.ndarray
) -> np.ndarray:
    """Drift vectors of a batch of observations (gathered in chunks to bound memory).

    Parameters
    ----------
    omega : ndarray, shape (R, K)
        Frequencies of the identities of a table, rad/s.
    coef : ndarray, shape (R, 2, K, D)
        Their coefficients (:func:`draw_drift`).
    rows : ndarray, shape (n,), int
        Table row of each observation's identity.
    time : ndarray, shape (n,)
        Observation times, s.

    Returns
    -------
    ndarray, shape (n, D), float32
    """
    rows = np.asarray(rows, dtype=np.int64).reshape(-1)
    time = np.asarray(time, dtype=np.float64).reshape(-1)
    out = np.empty((len(rows), coef.shape[-1]), np.float32)
    for start in range(0, len(rows), _CHUNK):
        r = rows[start : start + _CHUNK]
        phase = omega[r] * time[start : start + _CHUNK, None]
        c = np.cos(phase).astype(np.float32)
        s = np.sin(phase).astype(np.float32)
        part = np.einsum("nk,nkd->nd", c, coef[r, 0])
        part += np.einsum("nk,nkd->nd", s, coef[r, 1])
        out[start : start + _CHUNK] = part
    return out


class DriftTable:
    """Drift coefficients of the identities met so far, by table row.

    Parameters
    ----------
    scales : ndarray, shape (D,)
        Per-coordinate standard deviations of the drift.
    correlation_time : float
        ``ℓ``, s.
    n_terms : int
        ``K``.
    """

    def __init__(self, scales: np.ndarray, correlation_time: float, n_terms: int = N_TERMS) -> None:
        if correlation_time <= 0:
            raise ValueError(f"drift_time must be > 0, got {correlation_time}")
        self.scales = np.asarray(scales, dtype=np.float64)
        self.correlation_time = float(correlation_time)
        self.n_terms = int(n_terms)
        self._omega = np.zeros((0, self.n_terms))
        self._coef = np.zeros((0, 2, self.n_terms, len(self.scales)), np.float32)

    def set_row(self, row: int, g: np.random.Generator) -> None:
        """Draw the coefficients of table row ``row`` from the identity's stream ``g``."""
        if row >= len(self._omega):
            size = max(16, 2 * len(self._omega), row + 1)
            omega = np.zeros((size, self.n_terms))
            coef = np.zeros((size, *self._coef.shape[1:]), np.float32)
            omega[: len(self._omega)] = self._omega
            coef[: len(self._coef)] = self._coef
            self._omega, self._coef = omega, coef
        self._omega[row], self._coef[row] = draw_drift(
            g, self.scales, self.correlation_time, self.n_terms
        )

    def __call__(self, rows: np.ndarray, time: np.ndarray) -> np.ndarray:
        """Drift ``(n, D)`` float32 of table rows ``rows`` at times ``time`` (s)."""
        return evaluate_drift(self._omega, self._coef, rows, time)
