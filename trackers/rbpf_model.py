"""The RBPF's motion model and association scores (DESIGN.md §1), over stacked hypotheses.

:class:`MotionModel` is the constant-velocity Kalman model with noise proportional to each
box's height ``h`` (one setting serves near and far people). :class:`AssociationModel`
scores every (hypothesis, track, detection) triple for the proposal and for the target
likelihood. Arrays have leading axes ``(H, C)``: H association hypotheses of C track slots.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trackers.kalman import (
    CV_H,
    cv_initiate,
    cv_measurement_noise,
    cv_process_noise,
    cv_transition,
    kf_predict,
    kf_project,
)
from trackers.particles import ParticleTracks

_LOG_2PI = float(np.log(2.0 * np.pi))


@dataclass(frozen=True)
class MotionModel:
    """Constant-velocity box model; standard deviations are in box heights.

    Parameters
    ----------
    meas_pos, meas_size : float
        Measurement noise of the box centre and of its width/height (× h, pixels).
    accel : float
        White-acceleration noise (× h per s²).
    size_walk : float
        Random walk of width and height (× h per √s).
    init_vel : float
        Initial velocity uncertainty of a new track (× h per s).
    """

    meas_pos: float = 0.05
    meas_size: float = 0.08
    accel: float = 2.0
    size_walk: float = 0.1
    init_vel: float = 0.5

    def measurement_noise(self, h: np.ndarray) -> np.ndarray:
        """``R (..., 4, 4)`` for boxes of height ``h (...,)`` pixels."""
        return cv_measurement_noise(self.meas_pos * h, self.meas_size * h)

    def initiate(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """New-track states ``(k, 6)`` and covariances ``(k, 6, 6)`` from boxes ``z (k, 4)``."""
        h = z[:, 3]
        return cv_initiate(z, self.meas_pos * h, self.init_vel * h, self.meas_size * h)

    def predict(self, x: np.ndarray, P: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Predict stacked states ``(..., 6)`` by ``dt`` seconds; sizes stay >= 1 px."""
        h = np.maximum(x[..., 5], 1.0)
        Q = cv_process_noise(dt, self.accel * h, self.size_walk * h)
        x, P = kf_predict(x, P, cv_transition(dt), Q)
        x[..., 4:6] = np.maximum(x[..., 4:6], 1.0)
        return x, P

    def innovations(
        self, state: ParticleTracks, z: np.ndarray, gate: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Squared Mahalanobis distances ``(H, C, N)`` and ``log|S|`` ``(H, C)``.

        ``S = C P Cᵀ + R`` with ``R`` at the track's predicted height (as in the update).
        Pairs of dead slots, and pairs provably beyond ``gate`` (centre offset² larger than
        ``gate² · trace(S)``, a bound since ``d² >= ‖Δ‖² / λ_max(S)``), are ``inf`` without
        being computed.
        """
        R = self.measurement_noise(state.x[..., 5])
        z_pred, S = kf_project(state.x, state.P, CV_H, R)
        trace = np.einsum("...ii->...", S)
        dxy2 = (z[None, None, :, 0] - z_pred[..., 0, None]) ** 2
        dxy2 += (z[None, None, :, 1] - z_pred[..., 1, None]) ** 2
        near = state.alive[..., None] & (dxy2 <= gate * gate * trace[..., None])
        h, t, j = np.nonzero(near)
        d2 = np.full(near.shape, np.inf)
        if len(h):
            diff = z[j] - z_pred[h, t]
            S_inv = np.linalg.inv(S[h, t])
            d2[h, t, j] = np.maximum(np.einsum("ki,kij,kj->k", diff, S_inv, diff), 0.0)
        logdet = np.linalg.slogdet(S)[1]
        return d2, logdet


@dataclass(frozen=True)
class PairScores:
    """Scores of one frame. ``logits`` / ``loglik``: ``(H, C, N)``; births ``(H, N)``."""

    logits: np.ndarray
    loglik: np.ndarray
    birth_logit: np.ndarray
    birth_loglik: np.ndarray


@dataclass(frozen=True)
class AssociationModel:
    """Proposal and target scores of detection-to-track assignments.

    Parameters are those of :class:`trackers.rbpf.RBPFTracker` of the same names.
    """

    use_position: bool = True
    use_appearance: bool = True
    spatial: str = "gaussian"
    beta: float = 1.0
    gamma: float = 60.0
    gate: float = 6.0
    birth_distance: float = 4.5
    birth_appearance: float = 0.7
    p_detect: float = 0.5
    birth_prior: float = 20.0

    def scores(
        self,
        state: ParticleTracks,
        z: np.ndarray,
        feats: np.ndarray | None,
        motion: MotionModel,
    ) -> PairScores:
        """Score every (hypothesis, track, detection) triple and every birth.

        Parameters
        ----------
        state : ParticleTracks
            Predicted tracks of H hypotheses.
        z : ndarray, shape (N, 4)
            Detection boxes ``(cx, cy, w, h)``.
        feats : ndarray, shape (N, D), or None
            Appearance features (None: position only this frame, even for an
            appearance-only model).
        motion : MotionModel
        """
        n_h, n_det = state.alive.shape[0], len(z)
        appearance = self.use_appearance and feats is not None and state.mean.shape[-1] > 0
        position = self.use_position or not appearance  # no features: position alone
        if position:
            d2, logdet = motion.innovations(state, z, self.gate)
            ok = d2 <= self.gate**2
        else:
            ok = np.repeat(state.alive[..., None], n_det, axis=2)
        logits = np.zeros(ok.shape)
        loglik = np.full(ok.shape, np.log(self.p_detect))
        birth_logit = np.zeros((n_h, n_det))
        birth_ll = np.full((n_h, n_det), np.log(self.birth_prior))
        if position:
            d2 = np.where(ok, d2, 0.0)
            logdet_b = np.linalg.slogdet(2.0 * motion.measurement_noise(z[:, 3]))[1]
            if self.spatial == "gaussian":
                logits -= 0.5 * self.beta * (d2 + logdet[..., None])
                birth_logit -= 0.5 * self.beta * (self.birth_distance**2 + logdet_b)
            else:
                logits -= self.beta * np.sqrt(d2)
                birth_logit -= self.beta * self.birth_distance
            loglik -= 0.5 * (d2 + logdet[..., None] + 4 * _LOG_2PI)
            birth_ll -= 0.5 * (self.birth_distance**2 + logdet_b + 4 * _LOG_2PI)
        if appearance:
            app, app_birth = self._appearance(state, feats, ok)
            logits += app
            loglik += app
            birth_logit += app_birth
            birth_ll += app_birth
        logits[~ok] = -np.inf
        return PairScores(logits, loglik, birth_logit, birth_ll)

    def _appearance(
        self, state: ParticleTracks, feats: np.ndarray, ok: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Log appearance factors of every pair ``(H, C, N)`` and of a birth ``(H, N)``.

        With position on, the factor is the paper's softmin over the detection's candidate
        tracks, ``exp(-γ d_A) / Σ_candidates exp(-γ d_A)``, and a birth gets the neutral
        ``1 / K`` (``K`` candidates): appearance decides *which* nearby track a detection
        joins while the spatial score decides whether it starts a new one (a gallery's
        distance depends on how many features it has averaged, so an absolute appearance
        threshold would turn young tracks away). Appearance-only trackers compare
        ``exp(-γ d_A)`` with the birth score ``exp(-γ τ_A)`` instead.
        """
        score = -self.gamma * closest_bin_distance(state, feats, ok, self.birth_appearance)
        if not self.use_position:
            return score, np.full(ok.shape[::2], -self.gamma * self.birth_appearance)
        masked = np.where(ok, score, -np.inf)
        top = masked.max(axis=1, keepdims=True)
        top = np.where(np.isfinite(top), top, 0.0)
        total = np.exp(masked - top).sum(axis=1, keepdims=True)
        norm = np.log(np.maximum(total, 1e-300)) + top  # (H, 1, N)
        n_cand = ok.sum(axis=1)  # (H, N)
        birth = -np.log(np.maximum(n_cand, 1)).astype(np.float64)
        return np.where(ok, score - norm, 0.0), birth


def closest_bin_distance(
    state: ParticleTracks, feats: np.ndarray, ok: np.ndarray, neutral: float
) -> np.ndarray:
    """Distance from each detection to each candidate track's closest non-empty bin.

    Parameters
    ----------
    state : ParticleTracks
    feats : ndarray, shape (N, D)
    ok : ndarray, shape (H, C, N), bool
        Pairs to compute (others are 0).
    neutral : float
        Distance given to tracks without any feature.

    Returns
    -------
    ndarray, shape (H, C, N)
        As :func:`trackers.gallery.min_bin_distance`, evaluated on the candidate pairs only
        (the spatial gate leaves few per detection, so this is the cheap way).
    """
    out = np.zeros(ok.shape)
    h, t, j = np.nonzero(ok)
    if len(h) == 0:
        return out
    bins = state.bins[h, t]  # (k, L, D)
    f = feats[j]  # (k, D)
    d2 = (bins * bins).sum(-1) + (f * f).sum(-1)[:, None] - 2 * np.einsum("kld,kd->kl", bins, f)
    filled = state.counts[h, t] > 0
    best = np.where(filled, d2, np.inf).min(axis=1)
    no_bin = ~filled.any(axis=1)
    if no_bin.any():
        m = state.mean[h[no_bin], t[no_bin]]
        dm = ((m - f[no_bin]) ** 2).sum(-1)
        best[no_bin] = np.where(state.n_mean[h[no_bin], t[no_bin]] > 0, dm, neutral**2)
    out[h, t, j] = np.sqrt(np.maximum(best, 0.0))
    return out
