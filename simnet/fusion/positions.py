"""Position-gated cross-camera association: ground states shared with galleries.

A node tracking on the ground plane attaches each shared track's state (position,
velocity, covariance at the message's ``created_at``) to its gallery message. A receiver

1. predicts both its own and the remote states to a common time (the association time:
   message age and latency included) with the constant-velocity model (white
   acceleration ``position_accel`` m/s²);
2. for pairs seen at about the same time (last updates within ``overlap_s``), gates by the
   squared Mahalanobis distance ``d² = Δᵀ (P₁ + P₂)⁻¹ Δ`` of the predicted positions
   (``position_gate``, chi-square 99 % for 2 degrees of freedom); for pairs seen at
   different times (non-overlapping views) the gate is a transit-time plausibility check:
   the distance between the two last positions must not exceed ``max_walk_speed`` times
   the gap plus three position stds;
3. adds ``position_weight · d² / position_gate`` (a number in [0, position_weight] for
   accepted pairs, 0 for a plausible transit) to the appearance distance, so one threshold
   (``match_threshold``) decides.

Pairs where either side has no ground state are neither gated nor charged (appearance
decides alone: charging them rejects the many pairs where one track has ended, measured on
plaza_overlap as a drop of online multi-camera IDF1 from 0.69 to 0.44).
The ``positions`` policy shares no features: only position evidence can unite two tracks,
so it uses the Mahalanobis term alone and rules out transits and pairs without states
(``evidence_only``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trackers.ground_sort import CHI2_99_2DOF
from trackers.kalman import inv2


@dataclass(frozen=True)
class PositionParams:
    """The fusion section's position settings (see the module docstring)."""

    gate: float = CHI2_99_2DOF
    weight: float = 0.5
    accel: float = 0.5
    vel_sigma: float = 0.5
    overlap_s: float = 1.0
    max_walk_speed: float = 2.5


def pack_states(x: np.ndarray, P: np.ndarray) -> np.ndarray:
    """States ``(k, 4)`` and covariances ``(k, 4, 4)`` to wire rows ``(k, 7)``:
    ``x, y, ẋ, ẏ, P_xx, P_xy, P_yy``."""
    return np.column_stack([x[:, :4], P[:, 0, 0], P[:, 0, 1], P[:, 1, 1]])


def predict_positions(
    rows: np.ndarray, dt: np.ndarray, accel: float, vel_sigma: float
) -> tuple[np.ndarray, np.ndarray]:
    """Positions ``(k, 2)`` and their covariances ``(k, 2, 2)`` predicted ``dt (k,)`` s ahead.

    Only the position covariance travels on the wire; the prediction adds an isotropic
    velocity uncertainty ``vel_sigma`` m/s and white acceleration ``accel`` m/s²:
    ``P(dt) = P + (σ_v² dt² + σ_a² dt⁴ / 4) I``.
    """
    xy = rows[:, 0:2] + rows[:, 2:4] * dt[:, None]
    cov = np.empty((len(rows), 2, 2))
    cov[:, 0, 0] = rows[:, 4]
    cov[:, 0, 1] = cov[:, 1, 0] = rows[:, 5]
    cov[:, 1, 1] = rows[:, 6]
    grow = vel_sigma**2 * dt**2 + accel**2 * dt**4 / 4.0
    return xy, cov + grow[:, None, None] * np.eye(2)


def position_cost(
    own: np.ndarray,
    own_time: np.ndarray,
    own_last: np.ndarray,
    remote: np.ndarray,
    remote_time: np.ndarray,
    remote_last: np.ndarray,
    now: float,
    params: PositionParams,
    evidence_only: bool = False,
) -> np.ndarray:
    """The position term ``(a, b)`` added to the association distance (``inf``: gated out).

    Parameters
    ----------
    own, remote : ndarray, shape (a, 7), (b, 7)
        Wire rows (:func:`pack_states`); NaN rows have no state.
    own_time, remote_time : ndarray, shape (a,), (b,)
        Times of the states, s.
    own_last, remote_last : ndarray, shape (a,), (b,)
        Times the tracks were last updated by a detection, s.
    now : float
        Association time, s.
    params : PositionParams
    evidence_only : bool
        Only pairs seen at the same time and gated by position are allowed (``inf`` for
        transits and for pairs without states): the ``positions`` policy.
    """
    xa, Pa = predict_positions(own, np.maximum(now - own_time, 0.0), params.accel, params.vel_sigma)
    xb, Pb = predict_positions(
        remote, np.maximum(now - remote_time, 0.0), params.accel, params.vel_sigma
    )
    S = Pa[:, None] + Pb[None, :]
    Sinv, _ = inv2(S)
    diff = xa[:, None, :] - xb[None, :, :]
    d2 = np.einsum("abi,abij,abj->ab", diff, Sinv, diff)
    cost = np.where(d2 <= params.gate, params.weight * d2 / params.gate, np.inf)
    gap = np.abs(own_last[:, None] - remote_last[None, :])
    # transit plausibility: last known positions (not predicted across the gap)
    dist = np.hypot(own[:, None, 0] - remote[None, :, 0], own[:, None, 1] - remote[None, :, 1])
    sigma = np.sqrt(np.maximum(own[:, None, 4] + own[:, None, 6], 0.0)) + np.sqrt(
        np.maximum(remote[None, :, 4] + remote[None, :, 6], 0.0)
    )
    plausible = dist <= params.max_walk_speed * gap + 3.0 * sigma
    unproven = np.inf if evidence_only else 0.0
    transit = np.where(plausible, unproven, np.inf)
    cost = np.where(gap > params.overlap_s, transit, cost)
    missing = (
        ~np.isfinite(own[:, :2]).all(axis=1)[:, None]
        | ~np.isfinite(remote[:, :2]).all(axis=1)[None, :]
    )
    return np.where(missing, unproven, cost)
