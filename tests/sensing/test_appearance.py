"""Appearance features: identity separation, orientation dependence, determinism."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.sensing.appearance import AppearanceModel


def model(**kw: float) -> AppearanceModel:
    args = {
        "dim": 64,
        "n_facets": 8,
        "orientation_strength": 0.5,
        "separability": 1.0,
        "noise": 0.2,
        "camera_shift": 0.1,
    }
    args.update(kw)
    return AppearanceModel(**args, rng=np.random.default_rng(0), seed=42)  # type: ignore[arg-type]


def dist(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.linalg.norm(a - b, axis=-1)


def test_shape_dtype_and_unit_norm() -> None:
    m = model()
    f = m.features(np.array([1, 2, 3, -1]), np.array([0.0, 1.0, 2.0, 3.0]), camera_index=2)
    assert f.shape == (4, 64) and f.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(f, axis=1), 1.0, atol=1e-6)


def test_same_identity_closer_than_different_identities() -> None:
    m = model()
    rng = np.random.default_rng(1)
    ids = np.repeat(np.arange(1, 41), 10)
    f = m.features(ids, rng.uniform(-np.pi, np.pi, len(ids)), 0)
    d = np.linalg.norm(f[:, None] - f[None], axis=-1)
    same = ids[:, None] == ids[None]
    off = ~np.eye(len(ids), dtype=bool)
    assert d[same & off].mean() < 0.6 * d[~same].mean()
    # nearest neighbour of most observations is the same identity
    d[~off] = np.inf
    assert (ids[d.argmin(axis=1)] == ids).mean() > 0.9


@pytest.mark.parametrize("noise", [0.0, 0.2])
def test_without_orientation_strength_distance_ignores_viewing_angle(noise: float) -> None:
    m = model(orientation_strength=0.0, noise=noise)
    ids = np.repeat(np.arange(1, 201), 1)
    ref = m.features(ids, np.zeros(len(ids)), 0)
    means = []
    for deg in (45, 90, 180):
        other = m.features(ids, np.full(len(ids), np.radians(deg)), 0)
        means.append(dist(ref, other).mean())
    if noise == 0.0:
        np.testing.assert_allclose(means, 0.0, atol=1e-6)
    else:
        # equal means: the spread of a mean of 200 noise distances is about 0.004
        assert max(means) - min(means) < 0.02


def test_orientation_strength_makes_distance_grow_with_view_change() -> None:
    m = model(orientation_strength=0.8, noise=0.0)
    ids = np.arange(1, 301)
    ref = m.features(ids, np.zeros(len(ids)), 0)
    d = [
        dist(ref, m.features(ids, np.full(len(ids), np.radians(a)), 0)).mean()
        for a in (0, 20, 90, 180)
    ]
    assert d[0] == pytest.approx(0.0, abs=1e-6)
    assert d[0] < d[1] < d[2]
    assert d[3] > d[1]


def test_identities_agree_across_instances_and_call_order() -> None:
    a, b = model(noise=0.0), model(noise=0.0)
    fa = a.features(np.array([5, 9, 1]), np.array([0.3, 1.0, 2.0]), 1)
    b.features(np.array([77, 3]), np.zeros(2), 0)  # meet other people first
    fb = b.features(np.array([5, 9, 1]), np.array([0.3, 1.0, 2.0]), 1)
    np.testing.assert_allclose(fa, fb, atol=1e-7)
    c = AppearanceModel(64, 8, 0.5, 1.0, 0.0, 0.1, np.random.default_rng(0), seed=43)
    assert np.abs(c.features(np.array([5]), np.array([0.3]), 1) - fa[:1]).max() > 0.05


def test_camera_shift_moves_all_features_of_a_camera() -> None:
    m = model(noise=0.0, camera_shift=0.5)
    ids = np.arange(1, 101)
    f0 = m.features(ids, np.zeros(100), 0)
    f1 = m.features(ids, np.zeros(100), 1)
    shift = (f1 - f0).mean(axis=0)
    assert np.linalg.norm(shift) > 0.2  # a common direction, not random scatter
    np.testing.assert_allclose(m.features(ids, np.zeros(100), 0), f0, atol=1e-7)


def test_separability_controls_identity_spread() -> None:
    ids = np.arange(1, 201)
    cos = []
    for sep in (0.5, 2.0):
        f = model(separability=sep, orientation_strength=0.0, noise=0.0, camera_shift=0.0).features(
            ids, np.zeros(200), 0
        )
        g = f @ f.T
        cos.append(g[~np.eye(200, dtype=bool)].mean())
    # expected cosine about 1 / (1 + s^2): 0.8 and 0.2
    assert cos[0] == pytest.approx(0.8, abs=0.08)
    assert cos[1] == pytest.approx(0.2, abs=0.08)


def test_bad_parameters() -> None:
    with pytest.raises(ValueError, match="noise"):
        model(noise=-1.0)
    with pytest.raises(ValueError, match="view angles"):
        model().features(np.array([1, 2]), np.zeros(3))
