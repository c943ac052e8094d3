"""Look-alike identities and occlusion mixing of the appearance model."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from analysis.appearance_lookalike import fit_increasing, nearest_other_ratio
from simnet.sensing.appearance import AppearanceModel
from simnet.sensing.occlusion_mix import detection_cover, hide_covered_keypoints, main_occluder

N_IDS = 19  # as PETS09-S2L1


def _median_ratio(share: float, seeds: range, clusters: int = 8) -> float:
    vals = []
    for s in seeds:
        m = AppearanceModel(dim=128, identity_dim=6.3, effective_dim=14, seed=s,
                            lookalike_clusters=clusters, lookalike_share=share)  # fmt: skip
        means = np.stack([m.facets(i).mean(axis=0) for i in range(N_IDS)])
        vals.append(np.median(nearest_other_ratio(means)))
    return float(np.mean(vals))


def test_hand_built_nearest_other_ratio() -> None:
    means = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 3.0]])
    # pair distances 1, 3, sqrt(10): mean 2.3874; nearest others 1, 1, 3
    mean_pair = (1 + 3 + np.sqrt(10)) / 3
    np.testing.assert_allclose(nearest_other_ratio(means), np.array([1, 1, 3]) / mean_pair)


def test_no_lookalikes_is_bit_identical_to_the_plain_model() -> None:
    a = AppearanceModel(seed=4, identity_dim=6.0, effective_dim=12.0)
    b = AppearanceModel(seed=4, identity_dim=6.0, effective_dim=12.0, lookalike_clusters=0)
    np.testing.assert_array_equal(a.facets(3), b.facets(3))
    c = AppearanceModel(seed=4, identity_dim=6.0, effective_dim=12.0, lookalike_clusters=8)
    np.testing.assert_array_equal(a.facets(3), c.facets(3))  # K without a share: off


def test_cluster_members_share_the_centre_and_keep_the_spread() -> None:
    m = AppearanceModel(dim=256, seed=1, lookalike_clusters=3, lookalike_share=0.8)
    u = np.stack([m.facets(i).mean(axis=0) for i in range(60)]) - m._mean
    k = np.array([m.cluster_of(i) for i in range(60)])
    same = [np.dot(u[i], u[j]) for i in range(60) for j in range(i) if k[i] == k[j]]
    other = [np.dot(u[i], u[j]) for i in range(60) for j in range(i) if k[i] != k[j]]
    assert np.mean(same) > 0.5 * np.mean(np.sum(u * u, axis=1))  # ~ λ s² of s² + o²/n
    assert abs(np.mean(other)) < 0.1


def test_lookalike_prior_reproduces_a_target_nearest_neighbour_statistic() -> None:
    plain = _median_ratio(0.0, range(4))
    assert plain > 0.33  # the isotropic Gaussian draw: no look-alikes
    target = 0.15  # the median measured on a CNN's features of PETS09-S2L1
    # the share on a log scale of the within-cluster spread: λ = 1 - 10^-t
    t, _, values = fit_increasing(lambda v: _median_ratio(1 - 10**-v, range(4)), target, 0, 2.3)
    assert values[0] > values[-1]  # more shared cluster look, closer nearest other
    assert abs(_median_ratio(1 - 10**-t, range(4, 12)) - target) < 0.03  # fresh seeds


def _mixed_similarity(covered: float, occluder: int) -> tuple[float, float]:
    m = AppearanceModel(dim=64, noise=0.3, seed=2, occlusion_mix=1.2, rng=np.random.default_rng(0))
    n = 400
    f = m.features(np.full(n, 1), np.zeros(n), covered=np.full(n, covered),
                   occluder=np.full(n, occluder))  # fmt: skip
    own, occ = m.facets(1)[0], m.facets(2)[0]
    own, occ = own / np.linalg.norm(own), occ / np.linalg.norm(occ)
    return float((f @ own).mean()), float((f @ occ).mean())


def test_occlusion_mixing_is_monotone_in_the_covered_fraction() -> None:
    fractions = [0.0, 0.2, 0.4, 0.6, 0.8]
    own, occ = zip(*(_mixed_similarity(c, 2) for c in fractions), strict=True)
    assert all(a > b for a, b in itertools.pairwise(own))  # less and less oneself
    assert all(a < b for a, b in itertools.pairwise(occ))  # more and more the occluder
    bg_own, _ = zip(*(_mixed_similarity(c, -1) for c in fractions), strict=True)
    assert all(a > b for a, b in itertools.pairwise(bg_own))  # background too


def test_uncovered_or_off_changes_nothing() -> None:
    ids, ang = np.arange(5), np.linspace(0, 3, 5)
    plain = AppearanceModel(seed=3, rng=np.random.default_rng(1)).features(ids, ang)
    mixing = AppearanceModel(seed=3, rng=np.random.default_rng(1), occlusion_mix=1.0)
    np.testing.assert_array_equal(mixing.features(ids, ang, covered=np.zeros(5)), plain)
    off = AppearanceModel(seed=3, rng=np.random.default_rng(1))
    np.testing.assert_array_equal(off.features(ids, ang, covered=np.full(5, 0.7)), plain)


def test_occluder_and_hidden_keypoints_hand_built() -> None:
    boxes = np.array([[0.0, 0, 10, 40], [5.0, 0, 10, 50], [100.0, 0, 10, 40]])
    depth = np.array([2.0, 1.0, 3.0])  # box 1 is nearest, covering half of box 0
    np.testing.assert_array_equal(main_occluder(boxes, depth), [1, -1, -1])
    covered, occ = detection_cover(np.array([0, -1, 2]), np.array([0.5, 1, 1]), boxes, depth,
                                   np.array([7, 8, 9]))  # fmt: skip
    np.testing.assert_allclose(covered, [0.5, 0.0, 0.0])
    np.testing.assert_array_equal(occ, [8, -1, -1])
    kps = np.zeros((1, 4, 3))
    kps[0, :, 0] = [2.0, 8.0, 2.0, 8.0]  # x: right keypoints outside box 1, left ones inside
    kps[0, :, 1], kps[0, :, 2] = 10.0, 0.9
    out = hide_covered_keypoints(kps, np.array([0]), boxes, depth)
    np.testing.assert_array_equal(out[0, :, 2], [0.9, 0.0, 0.9, 0.0])
    np.testing.assert_array_equal(out[0, 1], [0.0, 0.0, 0.0])


@pytest.mark.parametrize("bad", [{"lookalike_share": 1.0}, {"occlusion_mix": -1.0}])
def test_bad_terms_are_rejected(bad: dict[str, float]) -> None:
    with pytest.raises(ValueError):
        AppearanceModel(lookalike_clusters=2, **bad)


def test_sway_off_is_bit_identical_and_on_moves_along_the_own_identity_part() -> None:
    kw = dict(dim=32, seed=5, noise=0.0, camera_shift=0.0, orientation_strength=0.0, drift=0.3)
    ids, angle, t = np.repeat(np.arange(4), 50), np.zeros(200), np.tile(np.arange(50.0), 4)
    plain = AppearanceModel(**kw).features(ids, angle, time=t)
    off = AppearanceModel(**kw, lookalike_sway=0.0).features(ids, angle, time=t)
    np.testing.assert_array_equal(plain, off)
    # no drift, no noise, no clusters: x ∝ m + (1 + σ g(t))·sep·u, so every view of a person
    # lies in the plane of the shared mean m and their identity vector u
    kw["drift"] = 0.0
    m = AppearanceModel(**kw, lookalike_sway=0.7)
    x = m.features(ids, angle, time=t).astype(np.float64)
    for i in range(4):
        plane = np.stack([m._mean, m.facets(i)[0] - m._mean], axis=1)
        q, _ = np.linalg.qr(plane)
        rows = x[ids == i]
        np.testing.assert_allclose(rows - rows @ q @ q.T, 0.0, atol=1e-5)
        coef = rows @ np.linalg.pinv(plane).T  # ∝ (1, 1 + σ g(t))
        assert np.std(coef[:, 1] / coef[:, 0]) > 0.1  # the own part sways over time


def test_sway_raises_the_variation_alignment_with_look_alikes() -> None:
    from analysis.appearance_lookalike import variation_alignment

    ids, t = np.repeat(np.arange(19), 120), np.tile(np.arange(120) / 7.0, 19)
    kw = dict(dim=128, seed=2, noise=0.3, drift=0.5, identity_dim=6.3, effective_dim=14.0,
              lookalike_clusters=8, lookalike_share=0.8)  # fmt: skip
    a0 = variation_alignment(AppearanceModel(**kw).features(ids, np.zeros(len(ids)), time=t), ids)
    a1 = variation_alignment(
        AppearanceModel(**kw, lookalike_sway=4.0).features(ids, np.zeros(len(ids)), time=t), ids
    )
    assert a0 < 0.06 < 0.1 < a1  # 0.11 on real colour-histogram features of PETS09-S2L1


def test_hand_built_variation_alignment() -> None:
    from analysis.appearance_lookalike import variation_alignment

    # three identities on the x axis (0, 1, 5); identity 0 varies along x and y by ±1 and ±2
    x = np.array([[1, 1, 0], [-1, 1, 0], [0, 1, 2], [0, 1, -2]], float)  # around (0, 1, 0)
    feats = np.concatenate([x / 10 + [0, 1, 0], [[1, 1, 0], [1, 1, 0]], [[5, 1, 0], [5, 1, 0]]])
    ids = np.array([0, 0, 0, 0, 1, 1, 2, 2])
    # features are normalised first, so compare with the formula on unit rows
    u = feats / np.linalg.norm(feats, axis=1, keepdims=True)
    mu = np.stack([u[ids == k].mean(axis=0) for k in range(3)])
    d = np.linalg.norm(mu[:, None] - mu[None], axis=2) + np.diag([np.inf] * 3)
    e = (mu[d.argmin(1)] - mu) / d.min(1)[:, None]
    dev = u - mu[ids]
    expected = ((dev * e[ids]).sum(1) ** 2).sum() / (dev**2).sum()
    assert variation_alignment(feats, ids) == pytest.approx(expected, rel=1e-12)
    assert 0.1 < expected < 0.3  # ±0.1 towards identity 1 (x) against ±0.2 along z: ~1/5
    # identities 1 and 2 do not vary: the statistic of identity 0's views alone is the same
    assert variation_alignment(feats, ids, ids == 0) == pytest.approx(expected, rel=1e-9)


def test_jitter_off_is_bit_identical_and_on_decorrelates_at_its_own_time_scale() -> None:
    kw = dict(dim=64, seed=3, noise=0.0, camera_shift=0.0, orientation_strength=0.0, drift=0.3)
    ids, angle = np.repeat(np.arange(40), 200), np.zeros(8000)
    t = np.tile(np.arange(200) * 0.05, 40)  # 20 fps for 10 s
    plain = AppearanceModel(**kw).features(ids, angle, time=t)
    np.testing.assert_array_equal(
        plain, AppearanceModel(**kw, jitter=0.0).features(ids, angle, time=t)
    )
    # jitter alone (no drift, noise or orientation): x ∝ m + sep·u + j·n(t); the jitter's
    # part of two views Δt apart correlates as exp(-Δt / ℓ_f) (exponential covariance), so
    # the mean squared difference of raw vectors is 2 j² (1 - exp(-Δt / ℓ_f))
    kw["drift"] = 0.0
    m = AppearanceModel(**kw, separability=0.0, jitter=0.2, jitter_time=0.4)
    x = m.features(ids, angle, time=t).astype(np.float64).reshape(40, 200, -1)
    # with only the mean and a small jitter, normalising barely bends the differences
    for lag_steps in (2, 8, 40):
        lag = lag_steps * 0.05
        d2 = ((x[:, lag_steps:] - x[:, :-lag_steps]) ** 2).sum(-1).mean()
        expected = 2 * 0.2**2 * (1 - np.exp(-lag / 0.4)) / (1 + 0.2**2)
        assert d2 == pytest.approx(expected, rel=0.15), lag
    with pytest.raises(ValueError, match="jitter"):
        AppearanceModel(jitter=-0.1)
    with pytest.raises(ValueError, match="jitter_time"):
        AppearanceModel(jitter=0.1, jitter_time=0.0)
