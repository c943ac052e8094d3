"""Fit the synthetic appearance model to real re-ID features by moment matching.

The model (``simnet.sensing.appearance``) writes an observation ``a`` of identity ``i``, at
orientation coordinate ``u_a`` (0 = back view, 1 = front view) and time ``t_a``, before the
normalisation to unit length, as::

    x_a = m + s·u_i + o·g_i(u_a) + d·n_i(t_a) + σ·ε_a

with ``g_i(u) = Σ_k h_k(u) v_ik`` the piecewise-linear interpolation between ``L`` facets
(hat functions ``h_k`` on ``L`` equally spaced knots over [0, 1]), ``n_i`` a stationary
process with correlation ``exp(-|τ|/ℓ)``, and every random vector of expected squared norm 1,
independent across identities. Then the covariance of two observations around the
population mean ``μ`` is, for the same identity,

    C_ab = E[(x_a - μ)·(x_b - μ)] = s² + o²·ρ_ab + d²·exp(-|t_a - t_b|/ℓ) + σ²·[a = b],
    ρ_ab = Σ_k h_k(u_a) h_k(u_b),

and 0 for different identities. (Unit-norm features divide all of it by a common squared
scale, which cancels: every parameter is returned relative to ``‖μ‖``, as the model has it.)

**Estimator.** The population mean is estimated by the mean of the identity means, ``μ̂``;
the products ``P_ab = (x_a - μ̂)·(x_b - μ̂)`` of all same-identity pairs then have an
expectation linear in ``(s², o², d², σ²)`` for a given ``ℓ``, including the exact
finite-sample bias of estimating ``μ`` from ``N`` identities whose observations are
correlated in time (:mod:`analysis.appearance_moments`). The four variances are fitted by
non-negative least squares over all pairs (each identity's pairs weighted by ``1 / n_i``, so
that every observation carries the same weight), ``ℓ`` by minimising the residual over a
log grid refined by a bounded scalar search. ``‖μ‖² = ‖μ̂‖² - tr Var(μ̂)``, the variance from
the same fitted covariance.

This is the decomposition of a look into identity, orientation, drift and white noise: a
pair long apart in time and seen from far-apart orientations shares only ``s²``; the same
orientation adds ``o²``; closeness in time adds the drift's correlation; only an
observation with itself adds the white noise.

**Effective dimensions** of the look (identity + orientation) and of its variation (drift +
white noise): participation ratios of the component covariance matrices, by split halves
and undone normalisation (:mod:`analysis.appearance_spectrum`).

Only observations with a defined orientation coordinate enter the fit.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar
from scipy.stats import rankdata

from analysis.appearance_moments import (
    COMPONENTS,
    Block,
    PairRegression,
    Times,
    corrected_structures,
    hat_weights,
    make_blocks,
    solve_nonnegative,
)
from analysis.appearance_spectrum import (
    difference_ratio,
    split_half_look_square,
    unnormalised_dims,
    variation_differences,
)

__all__ = [
    "COMPONENTS",
    "AppearanceFit",
    "fit_appearance",
    "hat_weights",
    "orientation_from_angle",
    "orientation_from_s2t",
]


def orientation_from_s2t(s2t: np.ndarray) -> np.ndarray:
    """Orientation coordinate ``(n,)`` in (0, 1) from S2T ratios by rank (NaN kept).

    The S2T ratio falls monotonically from back views (large, positive) to front views
    (large, negative), but its scale depends on the pose estimator; its empirical
    distribution function does not. ``u = 1 - F(s2t)``, 0 = back, 1 = front (ties share
    their mean rank), the model's ``|a| / π`` when views are spread evenly.
    """
    r = np.asarray(s2t, dtype=np.float64).reshape(-1)
    out = np.full(len(r), np.nan)
    ok = np.isfinite(r)
    if ok.any():
        out[ok] = 1.0 - (rankdata(r[ok]) - 0.5) / ok.sum()
    return out


def orientation_from_angle(view_angle: np.ndarray) -> np.ndarray:
    """Orientation coordinate ``|a| / π`` ``(n,)`` in [0, 1] of relative viewing angles (rad)."""
    a = np.asarray(view_angle, dtype=np.float64).reshape(-1)
    return np.abs(np.mod(a + np.pi, 2 * np.pi) - np.pi) / np.pi


@dataclass(frozen=True)
class AppearanceFit:
    """Fitted appearance parameters (norms relative to the population mean's norm).

    Attributes
    ----------
    separability, orientation_strength, drift, noise : float
        Norms of the identity, orientation, drift and white-noise components.
    drift_time : float
        Correlation time of the drift, s.
    jitter, jitter_time : float
        Norm and correlation time (s) of the fast time-correlated component of a fit with
        two time scales (0 and NaN with one).
    identity_dim, effective_dim : float
        Participation ratios of the model's (raw, power-law) spectra of the look (identity
        and facets) and of its variation (drift and noise); NaN when not estimable.
    unit_dims : tuple of float
        The same two ratios measured on the unit-norm features themselves.
    n_facets : int
        Knots of the orientation interpolation (the model's mirror-symmetric facets).
    mean_norm : float
        ``‖μ‖`` of the (unit-norm) features.
    variances : ndarray, shape (4,) or (5,)
        ``s², o², d², σ²`` (and the jitter's ``j²``) in squared feature units
        (:data:`COMPONENTS`).
    n_observations, n_identities : int
        Observations (with an orientation) and identities that entered the fit.
    lag_profile : dict
        ``lag`` (bin means, s), ``observed`` and ``fitted`` mean same-identity products
        relative to ``‖μ‖²``, ``pairs`` per bin; the first bin is each observation with
        itself (lag 0).
    """

    separability: float
    orientation_strength: float
    drift: float
    drift_time: float
    noise: float
    identity_dim: float
    effective_dim: float
    unit_dims: tuple[float, float]
    n_facets: int
    mean_norm: float
    variances: np.ndarray
    n_observations: int
    n_identities: int
    lag_profile: dict[str, list[float]] = field(default_factory=dict)
    jitter: float = 0.0
    jitter_time: float = float("nan")

    def model_params(self) -> dict[str, float | int | bool | None]:
        """Keyword parameters of ``AppearanceModel`` (one camera: no camera shift).

        ``jitter`` and ``jitter_time`` only for a fit with two time scales.
        """

        def dim(v: float) -> float | None:
            return float(v) if np.isfinite(v) else None

        extra = (
            {"jitter": self.jitter, "jitter_time": self.jitter_time}
            if np.isfinite(self.jitter_time)
            else {}
        )
        return extra | {
            "separability": self.separability,
            "orientation_strength": self.orientation_strength,
            "drift": self.drift,
            "drift_time": self.drift_time,
            "noise": self.noise,
            "effective_dim": dim(self.effective_dim),
            "identity_dim": dim(self.identity_dim),
            "n_facets": self.n_facets,
            "mirror_symmetric": True,
            "camera_shift": 0.0,
        }


def _fit_time(regression: PairRegression, bounds: tuple[float, float], n_grid: int) -> float:
    """Correlation time minimising the residual: log grid, then a bounded search."""

    def residual(log_ell: float) -> float:
        return solve_nonnegative(*regression.equations(float(np.exp(log_ell)))[:3])[1]

    grid = np.linspace(np.log(bounds[0]), np.log(bounds[1]), n_grid)
    values = [residual(g) for g in grid]
    k = int(np.argmin(values))
    lo, hi = grid[max(k - 1, 0)], grid[min(k + 1, n_grid - 1)]
    best = minimize_scalar(residual, bounds=(lo, hi), method="bounded", options={"xatol": 1e-3})
    return float(np.exp(best.x if best.fun <= values[k] else grid[k]))


def _fit_times(
    regression: PairRegression,
    bounds: tuple[float, float],
    fast_bounds: tuple[float, float],
    n_grid: int,
    n_refine: int = 2,
) -> tuple[float, float]:
    """Drift and jitter correlation times ``(ℓ, ℓ_f)``, ``ℓ_f < ℓ``, minimising the residual.

    A log grid over both (only pairs with ``ℓ_f < ℓ``), then ``n_refine`` rounds of a
    7 × 7 grid spanning one step of the previous grid around its best point. Each round
    evaluates every kernel once per block (:meth:`PairRegression.kernel_summaries`).
    """
    slow = np.linspace(np.log(bounds[0]), np.log(bounds[1]), n_grid)
    fast = np.linspace(np.log(fast_bounds[0]), np.log(fast_bounds[1]), max(3, n_grid // 2))
    best = (np.inf, slow[0], fast[0])
    for _ in range(n_refine + 1):
        logs = np.concatenate([slow, fast])
        summaries = regression.kernel_summaries(np.exp(logs))
        for i, a in enumerate(slow):
            for j, b in enumerate(fast):
                if b >= a:
                    continue
                eq = regression.assemble(summaries, (i, len(slow) + j))
                res = solve_nonnegative(*eq[:3])[1]
                if res < best[0]:
                    best = (res, a, b)
        step_s, step_f = slow[1] - slow[0], fast[1] - fast[0]
        slow = np.linspace(best[1] - step_s, best[1] + step_s, 7)
        fast = np.linspace(best[2] - step_f, best[2] + step_f, 7)
    return float(np.exp(best[1])), float(np.exp(best[2]))


def _span_bounded(bounds: tuple[float, float], blocks: list[Block]) -> tuple[float, float]:
    """``bounds`` with the upper end cut to the median time span of the identities' tracks.

    With two time scales a drift slower than the tracks cannot be told from the identity
    (both are constant within a track), and the residual then prefers to explain identity
    by drift: short tracks (TUD's 2.4 s median) gave a fit with no identity at all.
    """
    span = float(np.median([b.lags.max() for b in blocks]))
    return bounds[0], max(bounds[0] * 1.01, min(bounds[1], span))


def _lag_profile(
    blocks: list[Block], theta: np.ndarray, ell: Times, edges: np.ndarray, scale: float
) -> dict[str, list[float]]:
    """Observed and fitted mean same-identity products per lag bin, relative to ``scale``."""
    design, _ = corrected_structures(blocks, ell)
    nb = len(edges) + 1
    obs, fit, cnt, lag = np.zeros(nb), np.zeros(nb), np.zeros(nb), np.zeros(nb)
    for b, s in zip(blocks, design, strict=True):
        pred = np.tensordot(theta, s, axes=1).reshape(-1)
        k = np.where(np.eye(b.n, dtype=bool), 0, 1 + np.searchsorted(edges, b.lags, side="right"))
        k = np.minimum(k, nb - 1).reshape(-1)
        obs += np.bincount(k, b.products.reshape(-1), nb)
        fit += np.bincount(k, pred, nb)
        cnt += np.bincount(k, minlength=nb)
        lag += np.bincount(k, b.lags.reshape(-1), nb)
    keep = cnt > 0
    return {
        "lag": (lag[keep] / cnt[keep]).tolist(),
        "observed": (obs[keep] / cnt[keep] / scale).tolist(),
        "fitted": (fit[keep] / cnt[keep] / scale).tolist(),
        "pairs": cnt[keep].tolist(),
    }


def _effective_dims(
    x: np.ndarray,
    inverse: np.ndarray,
    times: np.ndarray,
    u: np.ndarray,
    hats: np.ndarray,
    ell: Times,
    theta: np.ndarray,
    mean_sq: float,
    rng: np.random.Generator,
    n_draws: int,
) -> tuple[tuple[float, float], tuple[float, float]]:
    """Raw and unit-norm participation ratios of the look and variation groups.

    NaN where not estimable: fewer than 6 identities, a group without variance, or fewer
    than two identities with pairs far apart in time at nearly one orientation.
    """
    nan = (float("nan"), float("nan"))
    rho_bar = float(np.mean((hats * hats).sum(axis=1)))
    traces = np.array([theta[0] + rho_bar * theta[1], theta[2:].sum()])
    if int(inverse.max()) + 1 < 6 or (traces <= 0).any():
        return nan, nan
    slow = ell if np.isscalar(ell) else ell[0]  # type: ignore[index]
    look = traces[0] ** 2 / split_half_look_square(x, inverse, times, hats, ell, rng)
    max_du = 0.25 / (hats.shape[1] - 1)  # a quarter of the knot spacing
    # drift decorrelated (3 correlation times), but never beyond half the median track
    spans = [np.ptp(times[inverse == i]) for i in range(int(inverse.max()) + 1)]
    min_lag = min(3.0 * slow, 0.5 * float(np.median(spans))) if theta[2] > 0 else 0.0
    var = difference_ratio(variation_differences(x, inverse, times, u, min_lag, max_du, rng))
    unit = np.clip(np.array([look, var]), 1.0, x.shape[1])
    if not np.isfinite(unit).all():
        return nan, (float(unit[0]), float(unit[1]))
    v = (float(traces[0] / mean_sq), float(traces[1] / mean_sq))
    raw = unnormalised_dims((float(unit[0]), float(unit[1])), v, x.shape[1], rng, n_draws)
    return raw, (float(unit[0]), float(unit[1]))


def _check(
    features: np.ndarray, ids: np.ndarray, times: np.ndarray, orientation: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    x = np.asarray(features, dtype=np.float64)
    ids, times = np.asarray(ids).reshape(-1), np.asarray(times, dtype=np.float64).reshape(-1)
    u = np.asarray(orientation, dtype=np.float64).reshape(-1)
    if x.ndim != 2 or not (len(x) == len(ids) == len(times) == len(u)):
        raise ValueError(
            f"expected features (n, D), ids, times, orientation (n,); got {x.shape}, "
            f"{ids.shape}, {times.shape}, {u.shape}"
        )
    keep = np.isfinite(u) & np.isfinite(x).all(axis=1) & np.isfinite(times)
    x, ids, times, u = x[keep], ids[keep], times[keep], u[keep]
    norm = np.linalg.norm(x, axis=1)
    if (norm <= 0).any():
        raise ValueError("features contain zero vectors")
    labels, counts = np.unique(ids, return_counts=True)
    if len(labels) < 3 or (counts < 2).any():
        raise ValueError(
            "need at least 3 identities with at least 2 observations each (with an "
            f"orientation); got {len(labels)} identities, smallest {counts.min(initial=0)}"
        )
    return x / norm[:, None], ids, times, u


def fit_appearance(
    features: np.ndarray,
    ids: np.ndarray,
    times: np.ndarray,
    orientation: np.ndarray,
    n_knots: int = 8,
    drift_time_bounds: tuple[float, float] = (0.05, 120.0),
    n_grid: int = 17,
    lag_edges: np.ndarray | None = None,
    rng: np.random.Generator | None = None,
    n_draws: int = 5000,
    time_scales: int = 1,
    jitter_time_bounds: tuple[float, float] = (0.02, 5.0),
) -> AppearanceFit:
    """Fit identity, orientation, drift and white-noise strengths to re-ID features.

    Parameters
    ----------
    features : ndarray, shape (n, D)
        Re-ID features (normalised to unit length here).
    ids : ndarray, shape (n,)
        Identity of each observation.
    times : ndarray, shape (n,)
        Observation times, s.
    orientation : ndarray, shape (n,)
        Orientation coordinate in [0, 1] (:func:`orientation_from_s2t`,
        :func:`orientation_from_angle`); NaN rows are left out.
    n_knots : int
        Facets ``L`` of the orientation interpolation.
    drift_time_bounds : tuple of float
        Search range of the correlation time, s.
    n_grid : int
        Log-grid points of the correlation-time search.
    lag_edges : ndarray, optional
        Lag bin edges (s) of the diagnostic :attr:`AppearanceFit.lag_profile`; default
        a log scale from 0.1 s to 100 s.
    rng : numpy.random.Generator, optional
        Monte Carlo draws of the normalisation correction of the effective dimension
        (default: a generator seeded with 0, so that a fit is deterministic).
    n_draws : int
        Number of those draws.
    time_scales : int
        1: one time-correlated component (the drift); 2: also a fast one (the jitter:
        pose, gait and framing that change within a second), so that white noise is only
        what differs between two frames taken at the same instant. Video at a higher frame
        rate than the fit's sees the difference: its neighbouring frames are then nearly
        identical, as real ones are.
    jitter_time_bounds : tuple of float
        Search range of the jitter's correlation time, s (two time scales; the drift's
        range is then also cut to the median track span, see :func:`_span_bounded`).

    Returns
    -------
    AppearanceFit

    Raises
    ------
    ValueError
        On mismatched shapes, zero features, or fewer than 3 identities with 2 observations.
    """
    x, ids, times, u = _check(features, ids, times, orientation)
    inverse = np.unique(ids, return_inverse=True)[1]
    hats = hat_weights(u, n_knots)
    blocks = make_blocks(x, inverse, times, hats)
    regression = PairRegression(blocks)
    if time_scales not in (1, 2):
        raise ValueError(f"time_scales must be 1 or 2, got {time_scales}")
    if time_scales == 1:
        ell: Times = _fit_time(regression, drift_time_bounds, n_grid)
    else:
        ell = _fit_times(
            regression, _span_bounded(drift_time_bounds, blocks), jitter_time_bounds, n_grid
        )
    gram, rhs, total, v = regression.equations(ell)
    theta, _ = solve_nonnegative(gram, rhs, total)
    mu_hat = np.mean([x[inverse == i].mean(axis=0) for i in range(len(blocks))], axis=0)
    mean_sq = float(mu_hat @ mu_hat - theta @ v)
    if mean_sq <= 0:
        raise ValueError("the population mean is not distinguishable from zero")
    rng = np.random.default_rng(0) if rng is None else rng
    raw, unit = _effective_dims(x, inverse, times, u, hats, ell, theta, mean_sq, rng, n_draws)
    rel = np.sqrt(theta / mean_sq)
    edges = np.geomspace(0.1, 100.0, 13) if lag_edges is None else np.asarray(lag_edges)
    return AppearanceFit(
        separability=float(rel[0]),
        orientation_strength=float(rel[1]),
        drift=float(rel[2]),
        drift_time=float(ell if np.isscalar(ell) else ell[0]),  # type: ignore[index]
        noise=float(rel[3]),
        identity_dim=raw[0],
        effective_dim=raw[1],
        unit_dims=unit,
        n_facets=int(n_knots),
        mean_norm=float(np.sqrt(mean_sq)),
        variances=theta,
        n_observations=len(x),
        n_identities=len(blocks),
        lag_profile=_lag_profile(blocks, theta, ell, edges, mean_sq),
        jitter=float(rel[4]) if time_scales == 2 else 0.0,
        jitter_time=float(ell[1]) if time_scales == 2 else float("nan"),  # type: ignore[index]
    )
