"""Fitting the appearance model to features: exact moment algebra and parameter recovery."""

from __future__ import annotations

import numpy as np
import pytest

from analysis.appearance_fit import (
    fit_appearance,
    hat_weights,
    orientation_from_angle,
    orientation_from_s2t,
)
from analysis.appearance_moments import PairRegression, corrected_structures, make_blocks
from analysis.appearance_spectrum import difference_ratio, unnormalised_dims
from tests.analysis.appearance_data import TRUE, walk_observations

#: Recovery tolerances of one seeded fit (30 people x 175 views): about 3 standard deviations
#: of the spread over 6 seeds (separability 0.05, orientation 0.10, drift 0.08, drift time
#: 0.19 s, noise 0.06, identity dim 1.4, effective dim 0.22).
TOLERANCE = {
    "separability": 0.15,
    "orientation_strength": 0.3,
    "drift": 0.25,
    "drift_time": 0.6,
    "noise": 0.18,
    "identity_dim": 4.0,
    "effective_dim": 1.5,
}


def test_orientation_coordinates() -> None:
    u = orientation_from_s2t(np.array([2.0, -1.0, np.nan, 0.5]))
    np.testing.assert_allclose(u, [1 - 2.5 / 3, 1 - 0.5 / 3, np.nan, 0.5])
    a = orientation_from_angle(np.array([0.0, np.pi, -np.pi / 2, 1.5 * np.pi, 2 * np.pi]))
    np.testing.assert_allclose(a, [0.0, 1.0, 0.5, 0.5, 0.0], atol=1e-12)


def test_hat_weights() -> None:
    h = hat_weights(np.array([0.0, 0.25, 0.5, 1.0]), 3)
    np.testing.assert_allclose(h, [[1, 0, 0], [0.5, 0.5, 0], [0, 1, 0], [0, 0, 1]])
    with pytest.raises(ValueError, match="n_knots"):
        hat_weights(np.zeros(2), 1)


def test_moment_equations_are_exact_for_the_estimated_mean() -> None:
    # x (n,) per dimension with a block-diagonal covariance C = Σ θ_c S_c; y = x - μ̂ with
    # μ̂ the mean of identity means is y = (I - A) x, so E[y yᵀ] = (I - A) C (I - A)ᵀ exactly.
    # Its identity blocks must equal Σ θ_c S̃_c.
    g = np.random.default_rng(0)
    sizes = [3, 5, 2]
    inverse = np.repeat(np.arange(3), sizes)
    times = g.uniform(0, 10, len(inverse))
    u = g.uniform(0, 1, len(inverse))
    blocks = make_blocks(g.standard_normal((len(inverse), 2)), inverse, times, hat_weights(u, 4))
    ell, theta = 1.7, np.array([0.8, 0.3, 0.5, 0.2])
    n = len(inverse)
    cov = np.zeros((n, n))
    avg = np.zeros((n, n))
    start = 0
    for b, k in zip(blocks, sizes, strict=True):
        s = slice(start, start + k)
        cov[s, s] = (
            theta[0] + theta[1] * b.rho + theta[2] * np.exp(-b.lags / ell) + theta[3] * np.eye(k)
        )
        avg[:, s] = 1.0 / (len(sizes) * k)
        start += k
    expected = (np.eye(n) - avg) @ cov @ (np.eye(n) - avg).T
    design, _ = corrected_structures(blocks, ell)
    start = 0
    for s_tilde, k in zip(design, sizes, strict=True):
        block = expected[start : start + k, start : start + k]
        np.testing.assert_allclose(np.tensordot(theta, s_tilde, axes=1), block, atol=1e-12)
        start += k
    # the cached regression builds the same normal equations as the explicit structures
    gram, rhs, total, _ = PairRegression(blocks).equations(ell)
    flat = [
        (s.reshape(4, -1), b.products.reshape(-1), 1.0 / b.n)
        for s, b in zip(design, blocks, strict=True)
    ]
    np.testing.assert_allclose(gram, sum(w * f @ f.T for f, _, w in flat), rtol=1e-12)
    np.testing.assert_allclose(rhs, sum(w * f @ p for f, p, w in flat), rtol=1e-12)
    assert total == pytest.approx(sum(w * p @ p for _, p, w in flat))


def test_difference_ratio_on_hand_built_differences() -> None:
    e = np.eye(3)
    # two groups spanning the same two axes: covariance diag(1, 1, 0), ratio 2
    assert difference_ratio([e[:2], e[:2]]) == pytest.approx(2.0)
    # three axes, unequal: 2 (e1), 1 (e2), 1 (e3) per group -> covariance ∝ diag(2, 1, 1)
    group = np.vstack([e[0], e[0], e[1], e[2]])
    assert difference_ratio([group, group, group]) == pytest.approx(16 / 6)
    assert np.isnan(difference_ratio([group]))


def test_normalisation_correction_vanishes_for_small_variation() -> None:
    raw = unnormalised_dims((5.0, 20.0), (1e-4, 1e-4), 32, np.random.default_rng(0))
    assert raw[0] == pytest.approx(5.0, rel=0.05) and raw[1] == pytest.approx(20.0, rel=0.05)
    # with a large variation, normalising spreads the covariance: the raw ratio is smaller
    raw = unnormalised_dims((5.0, 20.0), (1.5, 2.0), 32, np.random.default_rng(0))
    assert raw[0] < 5.0 and raw[1] < 20.0


def test_fit_recovers_the_parameters_of_the_synthetic_model() -> None:
    obs = walk_observations(seed=3)
    fit = fit_appearance(obs.features, obs.ids, obs.times, orientation_from_angle(obs.view_angle))
    got = fit.model_params()
    for key, tol in TOLERANCE.items():
        assert got[key] == pytest.approx(TRUE[key], abs=tol), key
    assert got["n_facets"] == 8 and got["camera_shift"] == 0.0
    lp = fit.lag_profile
    assert lp["lag"][0] == 0.0 and len(lp["observed"]) == len(lp["fitted"])
    # the fitted lag profile follows the observed one
    np.testing.assert_allclose(lp["fitted"], lp["observed"], rtol=0.15)


def test_fit_without_drift_finds_little_drift() -> None:
    obs = walk_observations(
        seed=5, drift=0.0, orientation_strength=0.8, noise=0.5, effective_dim=40.0
    )
    fit = fit_appearance(obs.features, obs.ids, obs.times, orientation_from_angle(obs.view_angle))
    # A drift much slower than a 25 s track is an identity offset to the fit: only the drift
    # variance that changes within a track, d²(1 - exp(-25 s / ℓ)), must be small (against
    # 0.25 of white noise), and the slow parts together must add up to the identity's.
    within = fit.drift**2 * (1.0 - np.exp(-25.0 / fit.drift_time))
    assert within < 0.05
    assert np.hypot(fit.separability, fit.drift) == pytest.approx(1.0, abs=0.2)
    assert fit.orientation_strength == pytest.approx(0.8, abs=0.2)
    assert fit.noise == pytest.approx(0.5, abs=0.1)


def test_bad_input() -> None:
    x = np.ones((4, 3))
    with pytest.raises(ValueError, match="expected features"):
        fit_appearance(x, np.zeros(3), np.zeros(4), np.zeros(4))
    with pytest.raises(ValueError, match="at least 3 identities"):
        fit_appearance(x, np.array([0, 0, 1, 1]), np.arange(4.0), np.zeros(4))
    with pytest.raises(ValueError, match="zero vectors"):
        fit_appearance(np.zeros((6, 3)), np.repeat([0, 1, 2], 2), np.arange(6.0), np.zeros(6))


@pytest.mark.slow
def test_fit_is_unbiased_over_seeds() -> None:
    """Mean over 6 seeds within 2.5 standard errors plus a 5 % margin (about 1 minute)."""
    keys = list(TOLERANCE)
    rows = []
    for seed in range(6):
        obs = walk_observations(seed=seed)
        u = orientation_from_angle(obs.view_angle)
        p = fit_appearance(obs.features, obs.ids, obs.times, u).model_params()
        rows.append([p[k] for k in keys])
    r = np.asarray(rows, dtype=np.float64)
    mean, err = r.mean(axis=0), r.std(axis=0, ddof=1) / np.sqrt(len(r))
    for k, m, e in zip(keys, mean, err, strict=True):
        assert abs(m - TRUE[k]) <= 2.5 * e + 0.05 * TRUE[k], (k, m, e)


#: Recovery tolerances with two time scales (24 people x 300 views at 12 fps): about twice
#: the largest error of seeds 0-3 (separability 0.95-1.04, orientation 0.47-0.62, drift
#: 0.92-1.08, drift time 5.5-7.1 s, jitter 0.77-0.91, jitter time 0.28-0.56 s, noise
#: 0.26-0.44).
TWO_SCALES = {"drift": 1.0, "drift_time": 6.0, "jitter": 0.8, "jitter_time": 0.4, "noise": 0.35}
TWO_SCALE_TOLERANCE = {
    "separability": 0.2,
    "orientation_strength": 0.3,
    "drift": 0.25,
    "drift_time": 3.0,
    "jitter": 0.3,
    "jitter_time": 0.25,
    "noise": 0.2,
}


def test_moment_equations_with_two_time_scales_are_exact() -> None:
    # as above, with a fast kernel exp(-|Δt| / ℓ_f) as a fifth component
    g = np.random.default_rng(1)
    sizes = [4, 3, 5]
    inverse = np.repeat(np.arange(3), sizes)
    times = g.uniform(0, 5, len(inverse))
    blocks = make_blocks(
        g.standard_normal((len(inverse), 3)), inverse, times, hat_weights(g.uniform(0, 1, 12), 3)
    )
    ells, theta = (2.5, 0.3), np.array([0.6, 0.2, 0.4, 0.1, 0.3])
    n = len(inverse)
    cov, avg, start = np.zeros((n, n)), np.zeros((n, n)), 0
    for b, k in zip(blocks, sizes, strict=True):
        s = slice(start, start + k)
        kern = [np.ones((k, k)), b.rho, np.exp(-b.lags / 2.5), np.eye(k), np.exp(-b.lags / 0.3)]
        cov[s, s] = np.tensordot(theta, np.stack(kern), axes=1)
        avg[:, s] = 1.0 / (len(sizes) * k)
        start += k
    expected = (np.eye(n) - avg) @ cov @ (np.eye(n) - avg).T
    design, v = corrected_structures(blocks, ells)
    assert len(v) == 5
    start = 0
    for s_tilde, k in zip(design, sizes, strict=True):
        block = expected[start : start + k, start : start + k]
        np.testing.assert_allclose(np.tensordot(theta, s_tilde, axes=1), block, atol=1e-12)
        start += k
    gram, rhs, _, v_reg = PairRegression(blocks).equations(ells)
    flat = [
        (s.reshape(5, -1), b.products.reshape(-1), 1.0 / b.n)
        for s, b in zip(design, blocks, strict=True)
    ]
    np.testing.assert_allclose(gram, sum(w * f @ f.T for f, _, w in flat), rtol=1e-12)
    np.testing.assert_allclose(rhs, sum(w * f @ p for f, p, w in flat), rtol=1e-12)
    np.testing.assert_allclose(v_reg, v, rtol=1e-12)
    # one time scale: the first four components, unchanged
    gram1, rhs1, _, _ = PairRegression(blocks).equations(2.5)
    np.testing.assert_allclose(gram1, gram[:4, :4], rtol=1e-12)
    np.testing.assert_allclose(rhs1, rhs[:4], rtol=1e-12)


def test_fit_recovers_two_time_scales() -> None:
    obs = walk_observations(seed=1, n_people=24, fps=12.0, **TWO_SCALES)
    u = orientation_from_angle(obs.view_angle)
    fit = fit_appearance(obs.features, obs.ids, obs.times, u, time_scales=2, n_draws=50)
    got = fit.model_params()
    truth = {**TRUE, **TWO_SCALES}
    for key, tol in TWO_SCALE_TOLERANCE.items():
        assert got[key] == pytest.approx(truth[key], abs=tol), key
    assert fit.jitter_time < fit.drift_time
    # the one-scale fit of the same features takes the jitter for white noise
    one = fit_appearance(obs.features, obs.ids, obs.times, u, n_draws=50)
    assert one.noise > fit.noise + 0.2 and "jitter" not in one.model_params()
    with pytest.raises(ValueError, match="time_scales"):
        fit_appearance(obs.features, obs.ids, obs.times, obs.times * 0 + 0.5, time_scales=3)
