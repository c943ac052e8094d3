"""The extended calibration recovers the parameters of crops drawn from the extended model."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.sensing.keypoints import KeypointParams
from simnet.sensing.occlusion import visible_fraction
from simnet.sensing.occlusion_mix import main_occluder
from simnet.vision.calibrate_extended import ExtendedFit, fit_extended, refit_population, validate
from simnet.vision.calibration_crops import SequenceCrops, synthetic_crops

LOOKS = {
    "dim": 64,
    "separability": 1.0,
    "orientation_strength": 0.5,
    "drift": 0.6,
    "drift_time": 3.0,
    "noise": 0.6,
    "effective_dim": 10.0,
    "identity_dim": 5.0,
    "n_facets": 8,
    "mirror_symmetric": True,
    "lookalike_clusters": 16,
    "lookalike_share": 0.6,
    "lookalike_sway": 0.0,
    "occlusion_mix": 1.0,
}
POSE = KeypointParams(
    flip_front=0.05, flip_back=0.3, pose_dropout=0.1, lateral_noise=0.04, hide_covered=True
)


def _walkers(n_ids: int = 40, n_frames: int = 200, fps: float = 4.0) -> SequenceCrops:
    """People crossing a 400 px image left or right, 15 s visits, boxes overlapping."""
    rng = np.random.default_rng(7)
    start = rng.integers(1, n_frames - 60, n_ids)
    x0, speed = rng.uniform(0, 400, n_ids), rng.choice([-3.0, 3.0], n_ids)
    height, y0 = rng.uniform(90, 160, n_ids), rng.uniform(20, 200, n_ids)
    toward = rng.random(n_ids) < 0.5
    rows = []
    for f in range(1, n_frames + 1):
        here = np.flatnonzero((f >= start) & (f < start + 60))
        if len(here) == 0:
            continue
        t = f - start[here]
        x = np.mod(x0[here] + speed[here] * t, 400.0)
        boxes = np.column_stack([x, y0[here], 0.4 * height[here], height[here]])
        depth = -(boxes[:, 1] + boxes[:, 3])
        vis = visible_fraction(boxes, depth)
        occ = main_occluder(boxes, depth)
        rel = np.where(toward[here], np.pi, 0.0) + 0.3 * np.sign(speed[here])
        for j, pid in enumerate(here):
            o = here[occ[j]] if occ[j] >= 0 else -1
            rows.append((f, pid, *boxes[j], rel[j], vis[j], o))
    a = np.array(rows, dtype=np.float64)
    n = len(a)
    return SequenceCrops(
        name="walkers",
        frame=a[:, 0].astype(np.int64),
        ids=a[:, 1].astype(np.int64),
        times=(a[:, 0] - 1) / fps,
        boxes=a[:, 2:6],
        rel_heading=a[:, 6],
        visibility=a[:, 7],
        covered=1.0 - a[:, 7],
        occluder=a[:, 8].astype(np.int64),
        group=a[:, 0].astype(np.int64),
        features=np.zeros((n, 64), np.float32),
        keypoints=np.zeros((n, 4, 3)),
    )


@pytest.fixture(scope="module")
def drawn() -> SequenceCrops:
    return synthetic_crops(_walkers(), LOOKS, POSE, seed=11)


BASE = {k: v for k, v in LOOKS.items() if not k.startswith(("lookalike", "occlusion"))}


def _check_new_terms(fit: ExtendedFit) -> None:
    looks, kp = fit.looks, fit.keypoints
    assert looks["lookalike_share"] == pytest.approx(0.6, abs=0.15)
    # the crops have no sway; the alignment of 40 people scatters by ~0.02 between draws,
    # which is worth σ of up to about 0.7 here
    assert looks["lookalike_sway"] < 1.0
    assert looks["occlusion_mix"] == pytest.approx(1.0, abs=0.3)
    assert kp.flip_back == pytest.approx(0.3, abs=0.06)
    assert kp.flip_front == pytest.approx(0.05, abs=0.04)
    assert kp.pose_dropout == pytest.approx(0.1, abs=0.04)
    assert kp.lateral_noise == pytest.approx(0.04, abs=0.02)
    assert kp.hide_covered
    # one pass: the sway, fitted after the share, moves the nearest-other ratio a little
    assert fit.fitted["lookalike"] == pytest.approx(fit.targets["lookalike"], abs=0.08)
    assert fit.fitted["alignment"] == pytest.approx(fit.targets["alignment"], abs=0.02)
    assert fit.fitted["occlusion_fall"] == pytest.approx(fit.targets["occlusion_fall"], abs=0.06)


def test_fit_recovers_the_new_terms_of_the_extended_model(drawn: SequenceCrops) -> None:
    assert (drawn.covered > 0.5).sum() > 300  # enough occluded crops for the curve
    # the base looks are the moment fit's, tested on their own in tests/analysis
    _check_new_terms(fit_extended(drawn, (0,), n_clusters=16, base=BASE, passes=1, n_grid=9))


@pytest.mark.slow
def test_fit_recovers_every_parameter_of_the_extended_model(drawn: SequenceCrops) -> None:
    fit = fit_extended(drawn, (0,), n_clusters=16, passes=1, n_grid=9)
    assert fit.looks["separability"] == pytest.approx(1.0, rel=0.2)
    assert fit.looks["noise"] == pytest.approx(0.6, rel=0.2)
    assert fit.looks["drift"] == pytest.approx(0.6, rel=0.3)
    _check_new_terms(fit)


def test_validation_of_the_generating_model_agrees_with_itself(drawn: SequenceCrops) -> None:
    table = validate(drawn, LOOKS, POSE, seeds=[0, 1])
    assert list(table["representation"][:2]) == ["full", "mean"]
    assert (table["difference"].abs() < 6.0).all()  # two draws of one model: seed spread only


SWAY = 1.0


@pytest.fixture(scope="module")
def swayed() -> SequenceCrops:
    """80 people (more than the fit's statistics need to pin the sway down), sway σ = 1."""
    return synthetic_crops(_walkers(80, 300), {**LOOKS, "lookalike_sway": SWAY}, POSE, seed=11)


@pytest.mark.slow
def test_fit_recovers_the_look_alike_sway(swayed: SequenceCrops) -> None:
    # λ, σ and κ of about 20-80 identities are only loosely determined (the variation
    # alignment of one draw scatters by about a third between seeds): stated tolerances
    fit = fit_extended(swayed, (0, 1), n_clusters=16, base=BASE, passes=2, n_grid=9)
    assert fit.looks["lookalike_sway"] == pytest.approx(SWAY, rel=0.5)
    assert fit.looks["lookalike_share"] == pytest.approx(0.6, abs=0.2)
    assert fit.looks["occlusion_mix"] == pytest.approx(1.0, abs=0.35)
    assert fit.fitted["alignment"] == pytest.approx(fit.targets["alignment"], abs=0.02)


def test_population_refit_finds_the_sway_of_other_crops() -> None:
    # fitted on crops without sway, refitted on crops of the same people with a strong one
    walkers = _walkers()
    plain = synthetic_crops(walkers, LOOKS, POSE, seed=11)
    strong = synthetic_crops(walkers, {**LOOKS, "lookalike_sway": 2.0}, POSE, seed=11)
    fit = fit_extended(plain, (0,), n_clusters=16, base=BASE, passes=1, n_grid=7)
    looks = refit_population(strong, fit, seeds=(0,), n_grid=7)
    assert looks["lookalike_sway"] > fit.looks["lookalike_sway"] + 0.5
    assert looks["occlusion_mix"] == fit.looks["occlusion_mix"]  # only λ and σ change
