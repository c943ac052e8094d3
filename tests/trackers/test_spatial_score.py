"""The RBPF's two spatial scores on a hand-built case, with exact values.

One track is born from a 40 × 100 px box at rest and predicted by 0.1 s; a detection
6 px right of and 4 px above it then scores against the track and a birth. With the noise
scales of the case (in box heights h = 100 px: measurement 0.05 / 0.08, initial velocity 0.5,
acceleration 2, size walk 0.1) the predicted covariance is, by hand,

- position: ``P = σ_p² + δt² σ_v² + σ_a² δt⁴ / 4 = 25 + 25 + 1 = 51`` px²,
- size: ``P = σ_m² + σ_s² δt = 64 + 10 = 74`` px²,

so the innovation covariance is ``S = diag(51 + 25, 51 + 25, 74 + 64, 74 + 64)`` =
``diag(76, 76, 138, 138)`` and ``d_M² = (36 + 16) / 76``. A birth is scored at
``d_M = birth_distance`` with ``S_b = 2R = diag(50, 50, 128, 128)``.
"""

from __future__ import annotations

import numpy as np
import pytest

from trackers import Detections
from trackers.geometry import ltwh_to_cxcywh
from trackers.rbpf import RBPFTracker

BETA = 0.7
BIRTH = 3.0
D2 = 52.0 / 76.0
LOG_DET_S = float(np.log(76.0 * 76.0 * 138.0 * 138.0))
LOG_DET_SB = float(np.log(50.0 * 50.0 * 128.0 * 128.0))


def _logits(form: str) -> tuple[float, float]:
    """Proposal logits of (the track, a birth) for the displaced detection."""
    tracker = RBPFTracker(
        n_particles=1,
        use_appearance=False,
        spatial_score=form,
        beta=BETA,
        birth_distance=BIRTH,
        gate=6.0,
        meas_pos=0.05,
        meas_size=0.08,
        accel=2.0,
        size_walk=0.1,
        init_vel=0.5,
        rng=np.random.default_rng(0),
    )
    tracker.step(Detections(np.array([[100.0, 100.0, 40.0, 100.0]]), np.ones(1)), 0.1)
    dets = Detections(np.array([[106.0, 96.0, 40.0, 100.0]]), np.ones(1))
    pool = tracker._state.pool
    tracker.motion.predict_inplace(pool.x[: pool.n], pool.P[: pool.n], 0.1)
    z = ltwh_to_cxcywh(dets.boxes)
    scores = tracker.assoc.scores(tracker._state, z, None, tracker.motion, np.zeros(1, np.int64))
    logit = scores.options.logit[:, 0, 0]
    assert logit.shape == (2,)  # the track, then the birth
    return float(logit[0]), float(logit[1])


def test_paper_form_is_the_softmin_over_the_mahalanobis_distance() -> None:
    track, birth = _logits("paper")
    assert track == pytest.approx(-BETA * np.sqrt(D2), abs=1e-12)
    assert birth == pytest.approx(-BETA * BIRTH, abs=1e-12)
    # the proposal's probability of joining the track: exp(-β d) / (exp(-β d) + exp(-β d_b))
    p = np.exp(track) / (np.exp(track) + np.exp(birth))
    assert p == pytest.approx(1.0 / (1.0 + np.exp(-BETA * (BIRTH - np.sqrt(D2)))), abs=1e-12)
    assert p == pytest.approx(0.82068, abs=1e-5)


def test_gaussian_form_is_the_tempered_gaussian_softmin() -> None:
    track, birth = _logits("gaussian")
    assert track == pytest.approx(-0.5 * BETA * (D2 + LOG_DET_S), abs=1e-9)
    assert birth == pytest.approx(-0.5 * BETA * (BIRTH**2 + LOG_DET_SB), abs=1e-9)
    p = np.exp(track) / (np.exp(track) + np.exp(birth))
    assert p == pytest.approx(0.92856, abs=1e-5)


def test_presets_use_the_paper_form_and_unknown_forms_are_refused() -> None:
    from trackers.registry import tracker_parameters

    for name in ("rbpf", "reid-mean", "reid-ori", "pos-mean", "pos-ori"):
        assert tracker_parameters(name)["spatial_score"] == "paper"
    with pytest.raises(ValueError, match="spatial_score"):
        RBPFTracker(spatial_score="mahalanobis")
