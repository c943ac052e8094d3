"""Moment equations of the appearance variance components (used by :mod:`.appearance_fit`).

For the observations of one identity (``n`` of them, centred on the estimated population mean
``μ̂``, the mean of the ``N`` identity means) the expected pair products are linear in the
component variances ``θ = (s², o², d², σ²)`` (identity, orientation, drift, white noise):

    E[y_a·y_b] = Σ_c θ_c S̃_c(a, b),   S̃_c = S_c - (r_c(a) + r_c(b)) / N + v_c

with the structure matrices ``S_c`` = ones, ``ρ`` (the orientation kernel), the drift kernel
``exp(-|t_a - t_b|/ℓ)`` and the identity; ``r_c(a)`` is row ``a``'s mean of ``S_c`` within
its identity and ``v_c = (1/N²) Σ_j mean(S_c of identity j)``. The two correction terms are
the exact finite-sample effect of estimating ``μ`` (``E[y_a·ē]`` and ``E[‖ē‖²]`` for the mean
error ``ē``). The same equations hold for outer products ``y_a y_bᵀ`` with ``θ_c`` replaced by
the component's covariance matrix, which gives each component's spectrum.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import nnls

COMPONENTS = ("identity", "orientation", "drift", "white", "jitter")
"""The variance components, in the order of every ``(4,)`` (or, with the second, fast time
scale, ``(5,)``) array here."""

Times = float | tuple[float, ...]
"""Correlation time(s) of the time-correlated components, s: the drift's ``ℓ``, or
``(ℓ, ℓ_f)`` with the jitter's (fast) time ``ℓ_f`` as well."""


def _times(ell: Times) -> tuple[float, ...]:
    out = (float(ell),) if np.isscalar(ell) else tuple(float(e) for e in ell)  # type: ignore[arg-type]
    if not 1 <= len(out) <= 2 or min(out) <= 0:
        raise ValueError(f"expected one or two positive correlation times, got {ell}")
    return out


def hat_weights(u: np.ndarray, n_knots: int) -> np.ndarray:
    """Weights ``(n, L)`` of ``L`` equally spaced hat functions over [0, 1] at ``u`` ``(n,)``."""
    if n_knots < 2:
        raise ValueError(f"n_knots must be >= 2, got {n_knots}")
    pos = np.clip(np.asarray(u, dtype=np.float64), 0.0, 1.0) * (n_knots - 1)
    return np.maximum(0.0, 1.0 - np.abs(pos[:, None] - np.arange(n_knots)[None, :]))


@dataclass
class Block:
    """One identity's observations, centred on ``μ̂``.

    Attributes
    ----------
    y : ndarray, shape (n, D)
        Centred features.
    products : ndarray, shape (n, n)
        ``y yᵀ``.
    lags : ndarray, shape (n, n)
        ``|t_a - t_b|``, s.
    rho : ndarray, shape (n, n)
        Orientation kernel ``Σ_k h_k(u_a) h_k(u_b)``.
    """

    y: np.ndarray
    products: np.ndarray
    lags: np.ndarray
    rho: np.ndarray

    @property
    def n(self) -> int:
        return len(self.y)


def make_blocks(
    x: np.ndarray, inverse: np.ndarray, times: np.ndarray, hats: np.ndarray
) -> list[Block]:
    """Blocks of unit features ``x (n, D)`` grouped by ``inverse`` (identity index 0..N-1).

    ``hats (n, L)`` are the orientation hat weights; the centre is the mean of the identity
    means.
    """
    n_ids = int(inverse.max()) + 1
    members = [np.flatnonzero(inverse == i) for i in range(n_ids)]
    mu = np.mean([x[m].mean(axis=0) for m in members], axis=0)
    out = []
    for m in members:
        y, t, h = x[m] - mu, times[m], hats[m]
        out.append(Block(y, y @ y.T, np.abs(t[:, None] - t[None, :]), h @ h.T))
    return out


def structures(block: Block, ell: Times) -> list[np.ndarray]:
    """The structure matrices ``S_c`` ``(n, n)`` of a block (:data:`COMPONENTS`).

    Four with one correlation time, five (the jitter's kernel last) with two.
    """
    n = block.n
    times = _times(ell)
    out = [np.ones((n, n)), block.rho, np.exp(-block.lags / times[0]), np.eye(n)]
    return out + [np.exp(-block.lags / t) for t in times[1:]]


def corrected_structures(blocks: list[Block], ell: Times) -> tuple[list[np.ndarray], np.ndarray]:
    """``S̃_c`` of every block, stacked ``(C, n, n)``, and the mean-variance terms ``v (C,)``.

    ``C`` is 4 with one correlation time, 5 with two.
    """
    n_ids = len(blocks)
    raw = [np.stack(structures(b, ell)) for b in blocks]
    v = sum(s.mean(axis=(1, 2)) for s in raw) / n_ids**2
    out = []
    for s in raw:
        r = s.mean(axis=2)
        out.append(s - (r[:, :, None] + r[:, None, :]) / n_ids + v[:, None, None])
    return out, np.asarray(v)


class PairRegression:
    """The weighted pair regression of the products on ``S̃``, for any correlation time.

    Each identity's pairs are weighted by ``1 / n`` (every observation carries the same
    weight). Only the drift's structure depends on ``ℓ``; the others, their Gram entries
    and right-hand sides are computed once.

    Parameters
    ----------
    blocks : list of Block
    """

    _FIXED = (0, 1, 3)  # identity, orientation, white: independent of ℓ
    _DRIFT = 2

    def __init__(self, blocks: list[Block]) -> None:
        self.blocks = blocks
        n_ids = len(blocks)
        self._weights = [1.0 / b.n for b in blocks]
        raw = [[np.ones((b.n, b.n)), b.rho, np.eye(b.n)] for b in blocks]
        self._v_fixed = np.array([sum(m[c].mean() for m in raw) for c in range(3)]) / n_ids**2
        self._fixed = []
        gram, rhs, total = np.zeros((3, 3)), np.zeros(3), 0.0
        for b, mats, w in zip(blocks, raw, self._weights, strict=True):
            s = np.stack(mats)
            r = s.mean(axis=2)
            s = s - (r[:, :, None] + r[:, None, :]) / n_ids + self._v_fixed[:, None, None]
            flat = s.reshape(3, -1)
            gram += w * flat @ flat.T
            rhs += w * flat @ b.products.reshape(-1)
            total += w * float((b.products * b.products).sum())
            self._fixed.append(flat)
        self._gram_fixed, self._rhs_fixed, self.total = gram, rhs, total

    def equations(self, ell: Times) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
        """Normal equations at correlation time(s) ``ell`` (s; see :data:`Times`).

        Returns
        -------
        gram : ndarray, shape (C, C)
            ``C`` = 4 with one time, 5 with two (:data:`COMPONENTS`).
        rhs : ndarray, shape (C,)
        total : float
            Weighted sum of squared products.
        v : ndarray, shape (C,)
            Mean-variance terms: ``tr Var(μ̂) = θ · v``.
        """
        times = _times(ell)
        return self.assemble(self.kernel_summaries(np.asarray(times)), tuple(range(len(times))))

    def kernel_summaries(self, ells: np.ndarray) -> dict[str, np.ndarray]:
        """The normal-equation pieces of many time kernels at once, one block at a time.

        For ``K`` correlation times, everything :meth:`equations` needs for any pair of them
        (the kernel-kernel Gram entries included), so that a grid over two times costs ``K``
        kernel evaluations per block instead of two per grid point.

        Parameters
        ----------
        ells : ndarray, shape (K,)
            Correlation times, s.

        Returns
        -------
        dict
            ``v (K,)`` mean-variance terms, ``cross (K, 3)`` Gram entries with the fixed
            components (identity, orientation, white), ``rhs (K,)``, ``gram (K, K)``.
        """
        ells = np.asarray(ells, dtype=np.float64).reshape(-1)
        n_ids = len(self.blocks)

        def kernels(b: Block) -> np.ndarray:  # (K, n, n); made twice: memory of one block
            return np.exp(-b.lags[None] / ells[:, None, None])

        v = sum(kernels(b).mean(axis=(1, 2)) for b in self.blocks) / n_ids**2
        cross, rhs = np.zeros((len(ells), 3)), np.zeros(len(ells))
        gram = np.zeros((len(ells), len(ells)))
        for b, fixed, w in zip(self.blocks, self._fixed, self._weights, strict=True):
            k = kernels(b)
            r = k.mean(axis=2)
            flat = (k - (r[:, :, None] + r[:, None, :]) / n_ids + v[:, None, None]).reshape(
                len(ells), -1
            )
            cross += w * flat @ fixed.T
            rhs += w * flat @ b.products.reshape(-1)
            gram += w * flat @ flat.T
        return {"v": v, "cross": cross, "rhs": rhs, "gram": gram}

    def assemble(
        self, summaries: dict[str, np.ndarray], picks: tuple[int, ...]
    ) -> tuple[np.ndarray, np.ndarray, float, np.ndarray]:
        """:meth:`equations` for the kernels ``picks`` (indices into :meth:`kernel_summaries`;
        the drift's first, then the jitter's)."""
        timed = [self._DRIFT, *range(4, 3 + len(picks))]
        c, idx = 3 + len(picks), list(self._FIXED)
        gram, rhs, v = np.zeros((c, c)), np.zeros(c), np.zeros(c)
        gram[np.ix_(idx, idx)] = self._gram_fixed
        rhs[idx], v[idx] = self._rhs_fixed, self._v_fixed
        for col, k in zip(timed, picks, strict=True):
            gram[col, idx] = gram[idx, col] = summaries["cross"][k]
            rhs[col], v[col] = summaries["rhs"][k], summaries["v"][k]
            for col2, k2 in zip(timed, picks, strict=True):
                gram[col, col2] = summaries["gram"][k, k2]
        return gram, rhs, self.total, v


def solve_nonnegative(gram: np.ndarray, rhs: np.ndarray, total: float) -> tuple[np.ndarray, float]:
    """Non-negative least squares from normal equations: ``θ (4,)`` and the residual."""
    ridge = 1e-12 * np.trace(gram) * np.eye(len(gram))
    chol = np.linalg.cholesky(gram + ridge)
    theta, _ = nnls(chol.T, np.linalg.solve(chol, rhs))
    return theta, float(total - 2 * rhs @ theta + theta @ gram @ theta)


def component_covariances(blocks: list[Block], ell: Times) -> np.ndarray:
    """Unbiased (unconstrained least-squares) covariance matrices ``(C, D, D)`` per component.

    The matrix form of the pair regression: ``Σ̂_c = Σ_c' (G⁻¹)_{cc'} Σ_i w_i Y_iᵀ S̃_c' Y_i``.
    Its traces are the unconstrained variances. ``C`` is 4 with one correlation time, 5 with
    two.
    """
    design, _ = corrected_structures(blocks, ell)
    c = len(design[0])
    gram = np.zeros((c, c))
    dim = blocks[0].y.shape[1]
    moments = np.zeros((c, dim, dim))
    for b, s in zip(blocks, design, strict=True):
        flat = s.reshape(c, -1)
        w = 1.0 / b.n
        gram += w * flat @ flat.T
        moments += w * np.einsum("an,cab,bm->cnm", b.y, s, b.y, optimize=True)
    return np.einsum("cd,dnm->cnm", np.linalg.inv(gram), moments)
