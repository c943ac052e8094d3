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

Which pairs are measured is the caller's choice (the agent's ``registration.source``). For
position-only association, whose matches are themselves made with the unregistered gate,
:meth:`OffsetEstimate.consensus` picks them without any association: the differences
``x_b − x_a`` of *every* pair of current tracks of the two nodes, over the last
``window_s`` s, pile up at the offset for the pairs that are one person and spread over
tens of metres for the others; the mode of their kernel density (Gaussian, bandwidth
``h``: the densest difference, refined by mean shift) is the consensus offset, and the
current pairs within ``2 h`` of it — each the only one in its row and column — are the
measurements. Differences longer than ``max_offset`` are left out.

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
    bandwidth: float = 1.0  # m, of the consensus
    window_s: float = 10.0  # s, of the consensus
    max_offset: float = 10.0  # m, largest difference the consensus considers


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
    window: list[tuple[float, np.ndarray]] = field(default_factory=list)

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

    def consensus(self, t: float, z: np.ndarray, params: RegistrationParams) -> np.ndarray | None:
        """The consensus offset ``(2,)`` m of the differences seen over the last
        ``window_s`` s, ``z (n, 2)`` of time ``t`` included (None: none within
        ``max_offset``); the mode is sought among the current differences."""
        z = z[np.hypot(z[:, 0], z[:, 1]) <= params.max_offset]
        self.window = [(s, d) for s, d in self.window if s > t - params.window_s]
        if len(z):
            self.window.append((t, z))
        if not len(z):
            return None
        points = np.concatenate([d for _, d in self.window])
        return density_mode(points, z, params.bandwidth)


def density_mode(points: np.ndarray, starts: np.ndarray, h: float, iters: int = 5) -> np.ndarray:
    """Mode ``(2,)`` of the Gaussian kernel density (bandwidth ``h``) of ``points (n, 2)``:
    the densest of ``starts (m, 2)``, then ``iters`` mean-shift steps."""
    d2 = ((starts[:, None, :] - points[None, :, :]) ** 2).sum(axis=-1)
    mode = starts[int(np.argmax(np.exp(-d2 / (2 * h * h)).sum(axis=1)))]
    for _ in range(iters):
        w = np.exp(-((points - mode) ** 2).sum(axis=1) / (2 * h * h))
        mode = w @ points / w.sum()
    return mode


def unique_near(
    z: np.ndarray, r: np.ndarray, c: np.ndarray, mode: np.ndarray, radius: float
) -> np.ndarray:
    """Mask ``(n,)`` of pairs ``(r, c)`` whose difference ``z (n, 2)`` is within ``radius``
    of ``mode`` and that are the only such pair of their row and of their column."""
    near = np.hypot(*(z - mode).T) <= radius
    rows = np.bincount(r[near], minlength=int(r.max(initial=-1)) + 1)
    cols = np.bincount(c[near], minlength=int(c.max(initial=-1)) + 1)
    return near & (rows[r] == 1) & (cols[c] == 1)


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

    def consensus_pairs(
        self,
        sender: int,
        now: float,
        own: tuple[np.ndarray, np.ndarray],
        remote: tuple[np.ndarray, np.ndarray],
        pairs: tuple[np.ndarray, np.ndarray],
        params: PositionParams,
    ) -> np.ndarray:
        """Mask of candidate ``pairs = (own rows (n,), remote rows (n,))`` of the tracks
        ``own = (rows (a, 7), times (a,))``, ``remote`` likewise, near the consensus offset
        (see the module docstring)."""
        r, c = pairs
        est = self.estimate(sender)
        if est is None:
            return np.zeros(len(r), bool)
        z, _ = pair_measurements(own[0][r], own[1][r], remote[0][c], remote[1][c], now, params)
        mode = est.consensus(now, z, self.params)
        if mode is None or len(r) == 0:
            return np.zeros(len(r), bool)
        return unique_near(z, r, c, mode, 2.0 * self.params.bandwidth)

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
