"""Sensor registration: the relative ground-frame offset of each remote platform.

Every platform places a person at ``p + β_i + ε``: the true position ``p``, the platform's
horizontal GNSS bias ``β_i`` (2,) m — a first-order Gauss–Markov process of stationary std
``σ_i`` per axis and time constant ``τ_i`` s, common to every person it sees — and a
per-track error ``ε`` (tracking, attitude, white GNSS noise). Two platforms' positions of
one person therefore differ by their *relative* bias ``o = β_s − β_r`` plus noise. One
camera cannot observe its own bias, but a receiver ``r`` can estimate ``o`` for every
sender ``s`` from the track pairs its association matched (sensor registration), and then
compare the sender's positions shifted by ``−ô`` with a covariance holding only the
uncertainty of ``ô`` instead of both platforms' full bias variance.

Model, per (receiver, sender) pair; state ``ô`` (2,) m, covariance ``Σ`` (2, 2) m²:

- prior: ``ô = 0``, ``Σ₀ = (σ_s² + σ_r²) I`` (two independent biases);
- prediction over ``dt`` s: ``ô ← φ ô``, ``Σ ← φ² Σ + Q`` with ``φ = exp(−dt/τ_o)`` and
  ``Q = Σ_i σ_i² (1 − exp(−2 dt/τ_i)) I`` (the variance both biases gain);
  ``τ_o = (σ_s² τ_s + σ_r² τ_r) / (σ_s² + σ_r²)`` — exact when ``τ_s = τ_r`` (the
  difference of two Gauss–Markov processes with one time constant is one), an
  approximation of the decay otherwise. Without measurements ``Σ`` returns to ``Σ₀``;
- measurement: a matched pair (receiver's track ``a``, sender's track ``b``) both predicted
  to the association time, ``z = x_b − x_a`` (2,) m with ``R = s (P_a + P_b)``: the pair's
  shared position covariances (absolute pose error included) times a scale ``s`` (below);
- gate: innovation ``ν = z − ô``, ``S = R + Σ``; the pair is used only if
  ``νᵀ S⁻¹ ν ≤ gate`` (chi-square, 2 dof) — a wrong match metres away is rejected;
- update: the accepted pairs of one association, all gated against the same predicted
  state, in information form (sequential Kalman updates without re-gating):
  ``Σ⁺ = (Σ⁻¹ + Σ_k R_k⁻¹)⁻¹``, ``ô⁺ = Σ⁺ (Σ⁻¹ ô + Σ_k R_k⁻¹ z_k)``.

Covariance scale ``s`` (1 unless ``adapt``): a shared covariance carries the platform's
whole absolute pose error, most of it slow (the vertical GNSS bias, a radial scale about
each camera; the attitude errors), and over the small region two views share such errors
are largely a translation too, which ``ô`` absorbs: what is left of two positions'
disagreement once registered is much less than ``P_a + P_b`` says. With ``adapt`` the
scale follows the innovations (innovation-based adaptive estimation): after an update with
``n`` accepted pairs, ``s ← (1 − α) s + α s · mean_k(ν_kᵀ S_k⁻¹ ν_k) / 2`` (the normalized
innovation squared of a consistent filter has mean 2), ``α = n / (n + memory)``, clipped to
``[scale_min, 1]``.

Pairs measured again and again (every batch) are treated as independent, so ``Σ`` is
optimistic when the per-track errors are correlated in time; the process noise ``Q`` bounds
how small it gets.

Applied (:meth:`Registration.apply`), once ``min_pairs`` pairs were accepted: the sender's
rows become ``x_b − ô`` with covariance ``s P_b + Σ``, the receiver's own ``s P_a``, so the
gate's pair covariance is ``s (P_a + P_b) + Σ``; before that, and for senders without a
bias model, rows pass unchanged (an unregistered pair is gated exactly as without
registration).

Pure numpy; no simulation state.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from simnet.fusion.positions import PositionParams, predict_positions
from trackers.ground_sort import CHI2_99_2DOF
from trackers.kalman import inv2


@dataclass(frozen=True)
class BiasModel:
    """One platform's horizontal GNSS bias: stationary std per axis (m), time constant (s)."""

    sigma: float
    tau: float


@dataclass(frozen=True)
class RegistrationParams:
    """Estimator settings (see the module docstring)."""

    gate: float = CHI2_99_2DOF
    min_pairs: int = 5
    adapt: bool = False
    scale_min: float = 0.1
    memory: float = 200.0  # pairs


@dataclass
class OffsetEstimate:
    """The relative offset of one sender: ``offset (2,)`` m, ``cov (2, 2)`` m² at ``time`` s."""

    own: BiasModel
    peer: BiasModel
    offset: np.ndarray = field(default_factory=lambda: np.zeros(2))
    cov: np.ndarray = field(default_factory=lambda: np.zeros((2, 2)))
    time: float | None = None
    scale: float = 1.0
    accepted: int = 0
    rejected: int = 0

    def __post_init__(self) -> None:
        self.cov = self.prior_var * np.eye(2)

    @property
    def prior_var(self) -> float:
        """Stationary variance per axis of the relative bias, m²."""
        return self.own.sigma**2 + self.peer.sigma**2

    def predict(self, t: float) -> None:
        """Propagate the estimate to ``t`` s (Gauss–Markov decay and process noise)."""
        if self.time is None or t <= self.time:
            self.time = t if self.time is None else max(self.time, t)
            return
        dt = t - self.time
        self.time = t
        prior = self.prior_var
        if prior <= 0.0:
            return
        tau = (self.own.sigma**2 * self.own.tau + self.peer.sigma**2 * self.peer.tau) / prior
        phi = math.exp(-dt / tau)
        q = sum(m.sigma**2 * (1.0 - math.exp(-2.0 * dt / m.tau)) for m in (self.own, self.peer))
        self.offset = phi * self.offset
        self.cov = phi**2 * self.cov + q * np.eye(2)

    def update(self, z: np.ndarray, P: np.ndarray, params: RegistrationParams) -> np.ndarray:
        """Fold in measurements ``z (n, 2)`` m of pair covariances ``P (n, 2, 2)`` m² (before
        the scale ``s``); returns the mask ``(n,)`` of the pairs that passed the gate."""
        if len(z) == 0 or self.prior_var <= 0.0:
            return np.zeros(len(z), bool)
        nu = z - self.offset
        Sinv, _ = inv2(self.scale * P + self.cov)
        nis = np.einsum("ni,nij,nj->n", nu, Sinv, nu)
        ok = nis <= params.gate
        self.accepted += int(ok.sum())
        self.rejected += int((~ok).sum())
        if not ok.any():
            return ok
        Rinv, _ = inv2(self.scale * P[ok])
        info = np.linalg.inv(self.cov) + Rinv.sum(axis=0)
        vec = np.linalg.solve(self.cov, self.offset) + np.einsum("nij,nj->i", Rinv, z[ok])
        cov = np.linalg.inv(info)
        self.cov = 0.5 * (cov + cov.T)
        self.offset = self.cov @ vec
        if params.adapt:
            alpha = ok.sum() / (ok.sum() + params.memory)
            target = self.scale * float(nis[ok].mean()) / 2.0
            scale = (1 - alpha) * self.scale + alpha * target
            self.scale = float(np.clip(scale, params.scale_min, 1.0))
        return ok


def scale_rows(rows: np.ndarray, scale: float) -> np.ndarray:
    """Wire rows ``(k, 7)`` with their position covariance multiplied by ``scale``."""
    out = rows.copy()
    out[:, 4:7] *= scale
    return out


def pair_measurements(
    own: np.ndarray,
    own_time: np.ndarray,
    remote: np.ndarray,
    remote_time: np.ndarray,
    now: float,
    params: PositionParams,
) -> tuple[np.ndarray, np.ndarray]:
    """Offsets ``z (n, 2)`` m and pair covariances ``P_a + P_b (n, 2, 2)`` m² of ``n`` pairs.

    ``own`` and ``remote`` are the pairs' wire rows ``(n, 7)``, their state times ``(n,)``
    s; both are predicted to ``now`` as the gate predicts them
    (:func:`simnet.fusion.positions.predict_positions`).
    """
    dt_a = np.maximum(now - own_time, 0.0)
    dt_b = np.maximum(now - remote_time, 0.0)
    xa, Pa = predict_positions(own, dt_a, params.accel, params.vel_sigma)
    xb, Pb = predict_positions(remote, dt_b, params.accel, params.vel_sigma)
    return xb - xa, Pa + Pb


class Registration:
    """The offsets of every sender as one receiver sees them.

    Parameters
    ----------
    params : RegistrationParams
    own : BiasModel or None
        The receiver's bias model (None: unknown, nothing is registered).
    peers : dict of int to BiasModel
        Bias models of the senders by node index.
    default : BiasModel or None
        The model of a sender missing from ``peers`` (None: such a sender is not registered).
    """

    def __init__(
        self,
        params: RegistrationParams,
        own: BiasModel | None,
        peers: dict[int, BiasModel],
        default: BiasModel | None = None,
    ) -> None:
        self.params = params
        self.own = own
        self.peers = dict(peers)
        self.default = default
        self.estimates: dict[int, OffsetEstimate] = {}

    def estimate(self, sender: int) -> OffsetEstimate | None:
        """The sender's estimate (created at the prior on first use; None: no bias model)."""
        est = self.estimates.get(sender)
        peer = self.peers.get(sender, self.default)
        if est is None and self.own is not None and peer is not None:
            est = OffsetEstimate(self.own, peer)
            if est.prior_var <= 0.0:
                return None
            self.estimates[sender] = est
        return est

    def apply(
        self, sender: int, now: float, own: np.ndarray, remote: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Rows ``(k, 7)`` to gate ``sender``'s tracks by: registered once ``min_pairs``
        were accepted, else unchanged."""
        est = self.estimate(sender)
        if est is None or est.accepted < self.params.min_pairs:
            return own, remote
        est.predict(now)
        remote = scale_rows(remote, est.scale)
        remote[:, 0:2] -= est.offset
        remote[:, 4] += est.cov[0, 0]
        remote[:, 5] += est.cov[0, 1]
        remote[:, 6] += est.cov[1, 1]
        return scale_rows(own, est.scale), remote

    def update(
        self,
        sender: int,
        now: float,
        own: tuple[np.ndarray, np.ndarray],
        remote: tuple[np.ndarray, np.ndarray],
        params: PositionParams,
    ) -> int:
        """Fold in matched pairs: ``own = (rows (n, 7), times (n,))`` and the sender's
        ``remote`` likewise, row ``k`` of each one pair; returns how many were accepted."""
        est = self.estimate(sender)
        if est is None or len(own[0]) == 0:
            return 0
        z, P = pair_measurements(own[0], own[1], remote[0], remote[1], now, params)
        est.predict(now)
        return int(est.update(z, P, self.params).sum())

    def summary(self) -> dict[str, dict[str, float | int]]:
        """Per sender: the offset (m), its std per axis (m), accepted and rejected pairs."""
        return {
            str(s): {
                "offset_x": float(e.offset[0]),
                "offset_y": float(e.offset[1]),
                "std_x": float(np.sqrt(e.cov[0, 0])),
                "std_y": float(np.sqrt(e.cov[1, 1])),
                "scale": e.scale,
                "accepted": e.accepted,
                "rejected": e.rejected,
            }
            for s, e in sorted(self.estimates.items())
        }
