"""Appearance drift (a Gaussian process per identity) and the variation spectrum."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.sensing.appearance import AppearanceModel
from simnet.sensing.drift import draw_drift, evaluate_drift
from simnet.sensing.spectrum import (
    look_scales,
    participation_ratio,
    power_law_exponent,
    power_law_spectrum,
)


def model(**kw: object) -> AppearanceModel:
    args: dict[str, object] = {
        "dim": 32,
        "noise": 0.0,
        "camera_shift": 0.0,
        "drift": 1.0,
        "drift_time": 2.0,
        "seed": 7,
        "rng": np.random.default_rng(0),
    }
    args.update(kw)
    return AppearanceModel(**args)  # type: ignore[arg-type]


def test_drift_is_a_pure_function_of_seed_identity_and_time() -> None:
    ids = np.array([4, 9, 4, 2, 11])
    t = np.array([0.0, 3.5, 10.0, 7.25, 1.0])
    a, b = model(), model()
    b.features(np.array([50, 2, 61]), np.zeros(3), 0, time=np.array([99.0, 1.0, 5.0]))
    fa = a.features(ids, np.zeros(5), 0, time=t)
    order = np.array([3, 0, 4, 2, 1])  # another query order, after meeting other people
    fb = b.features(ids[order], np.zeros(5), 0, time=t[order])
    np.testing.assert_array_equal(fa[order], fb)
    # one at a time and all at once agree too
    single = np.vstack([a.drift_vectors(ids[k : k + 1], t[k]) for k in range(5)])
    np.testing.assert_array_equal(single, b.drift_vectors(ids, t))
    # another camera sees the same drift (camera shift 0, no noise): the same features
    np.testing.assert_array_equal(a.features(ids, np.zeros(5), 3, time=t), fa)
    other = model(seed=8).drift_vectors(ids, t)
    assert np.abs(other - single).max() > 0.1


def test_drift_correlation_at_the_correlation_time_is_exp_minus_one() -> None:
    # 600 identities x 32 dims: the mean correlation of the random Fourier features over
    # identities has a standard error of about 0.01 (1/sqrt(2K) per identity / sqrt(600))
    m = model(drift_time=2.0)
    ids = np.arange(600)
    n0 = m.drift_vectors(ids, 0.0).astype(np.float64)
    norm = float((n0 * n0).sum(axis=1).mean())
    assert norm == pytest.approx(1.0, abs=0.06)
    for lag, expected in ((1.0, np.exp(-0.5)), (2.0, np.exp(-1.0)), (6.0, np.exp(-3.0))):
        n1 = m.drift_vectors(ids, 100.0 + lag).astype(np.float64)
        n0 = m.drift_vectors(ids, 100.0).astype(np.float64)
        assert float((n0 * n1).sum(axis=1).mean()) / norm == pytest.approx(expected, abs=0.05)
    far = m.drift_vectors(ids, 1000.0).astype(np.float64)
    assert float((n0 * far).sum(axis=1).mean()) == pytest.approx(0.0, abs=0.05)


def test_drift_moves_a_look_by_its_norm() -> None:
    # no orientation, no noise: the look of one person at two far-apart times differs by
    # drift * (n(t1) - n(t2)), expected squared norm 2 drift² before normalisation
    m = model(drift=0.5, orientation_strength=0.0, separability=0.0)
    ids = np.arange(400)
    raw0 = m.drift_vectors(ids, 0.0) * 0.5
    raw1 = m.drift_vectors(ids, 500.0) * 0.5
    assert float(((raw0 - raw1) ** 2).sum(axis=1).mean()) == pytest.approx(0.5, rel=0.1)


def test_zero_drift_ignores_time_and_draws_the_same_numbers() -> None:
    kw = {"noise": 0.3, "camera_shift": 0.2, "orientation_strength": 0.6, "drift": 0.0}
    a = model(**kw)
    b = AppearanceModel(32, 8, 0.6, 1.0, 0.3, 0.2, np.random.default_rng(0), seed=7)
    ids = np.array([1, -1, 3, 5, -1])
    ang = np.linspace(-3, 3, 5)
    for step in range(3):
        fa = a.features(ids, ang, step, time=np.full(5, 10.0 * step))
        fb = b.features(ids, ang, step)
        np.testing.assert_array_equal(fa, fb)
    assert a.rng.bit_generator.state == b.rng.bit_generator.state
    np.testing.assert_array_equal(a.drift_vectors(ids[ids >= 0], 3.0), 0.0)


def test_clutter_needs_no_time_and_bad_times_are_rejected() -> None:
    m = model()
    assert m.features(np.array([-1, -1]), np.zeros(2), 0).shape == (2, 32)
    with pytest.raises(ValueError, match="needs observation times"):
        m.features(np.array([1, -1]), np.zeros(2), 0)
    with pytest.raises(ValueError, match="2 person ids but 3 times"):
        m.features(np.array([1, 2]), np.zeros(2), 0, time=np.zeros(3))
    with pytest.raises(ValueError, match="drift_time"):
        model(drift_time=0.0)
    with pytest.raises(ValueError, match="drift must be"):
        model(drift=-1.0)


def test_evaluate_drift_matches_its_fourier_sum() -> None:
    g = np.random.default_rng(3)
    omega, coef = draw_drift(g, np.full(4, 0.5), 1.5, n_terms=3)
    t = np.array([0.0, 0.7, 2.0])
    got = evaluate_drift(omega[None], coef[None], np.zeros(3, np.int64), t)
    want = np.cos(np.outer(t, omega)) @ coef[0] + np.sin(np.outer(t, omega)) @ coef[1]
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-6)


def test_power_law_spectrum_has_the_requested_participation_ratio() -> None:
    assert participation_ratio(np.ones(10)) == pytest.approx(10.0)
    assert participation_ratio(np.array([1.0, 1.0, 0.0, 0.0])) == pytest.approx(2.0)
    for eff in (1.5, 7.0, 40.0):
        lam = power_law_spectrum(128, power_law_exponent(128, eff))
        assert lam.sum() == pytest.approx(1.0) and participation_ratio(lam) == pytest.approx(eff)
        assert (np.diff(lam) <= 0).all()
    assert power_law_exponent(64, 64.0) == 0.0
    np.testing.assert_allclose(look_scales(16, None), 0.25)
    with pytest.raises(ValueError, match="effective_dim"):
        look_scales(16, 17.0)


def test_effective_dims_shape_identity_and_variation_spreads() -> None:
    # identity looks drawn from a spectrum with PR 5, drift from one with PR 20: their
    # sample covariances (2000 identities; 64 dims) have about those ratios
    m = model(dim=64, identity_dim=5.0, effective_dim=20.0, orientation_strength=0.0)
    ids = np.arange(2000)
    facets = np.stack([m.facets(int(i))[0] for i in ids])
    look = facets - facets.mean(axis=0)
    drift = m.drift_vectors(ids, 0.0).astype(np.float64)
    for vectors, eff in ((look, 5.0), (drift, 20.0)):
        eig = np.linalg.eigvalsh(np.cov(vectors.T))
        assert participation_ratio(eig) == pytest.approx(eff, rel=0.1)
    assert m.identity_dim == 5.0 and m.effective_dim == 20.0
    # identity_dim defaults to effective_dim
    assert model(effective_dim=9.0).identity_dim == 9.0
