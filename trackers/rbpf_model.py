"""The RBPF's motion model and association scores, over stacked hypotheses.

:class:`MotionModel` is the constant-velocity Kalman model with noise proportional to each
box's height ``h`` (one setting serves near and far people). :class:`AssociationModel`
scores every association option of every hypothesis for the proposal and for the target
likelihood. Track-only quantities are computed per pool row ``(R, ...)``
(:class:`trackers.particles.TrackPool`); the options are laid out ``(K, N, H)``: K options
(candidate slots, then a birth) of N detections in draw order under H hypotheses.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trackers.arrays import flat_view, nonzero
from trackers.kalman import (
    CV_MEASURED,
    cv_measurement_noise,
    cv_predict,
    cv_predict_inplace,
)
from trackers.particles import ParticleTracks, TrackPool
from trackers.proposal import Options, option_slots

_LOG_2PI = float(np.log(2.0 * np.pi))
_S_DIAG = CV_MEASURED * 7  # flat (i, i) entries of the 6×6 P picked by C
_GATE_FIRST = 2048  # (pool row, detection) pairs from which gating comes before scoring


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

    def __post_init__(self) -> None:
        # Per-component multipliers of h (not fields: derived, for speed).
        sigma_meas = np.array([self.meas_pos, self.meas_pos, self.meas_size, self.meas_size])
        object.__setattr__(self, "_sigma_meas", sigma_meas)
        object.__setattr__(self, "_sigma_proc", np.array([self.accel, self.size_walk]))
        p, v, s = self.meas_pos, self.init_vel, self.meas_size
        object.__setattr__(self, "_sigma_init", np.array([p, v, p, v, s, s]))

    def measurement_noise(self, h: np.ndarray) -> np.ndarray:
        """``R (..., 4, 4)`` for boxes of height ``h (...,)`` pixels."""
        return cv_measurement_noise(self.meas_pos * h, self.meas_size * h)

    def measurement_var(self, h: np.ndarray) -> np.ndarray:
        """Diagonal of ``R``, ``(..., 4)`` in px², for boxes of height ``h (..., 1)`` pixels."""
        return (self._sigma_meas * h) ** 2

    def initiate(self, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """New-track states ``(k, 6)`` and covariances ``(k, 6, 6)`` from boxes ``z (k, 4)``
        (the numbers of :func:`trackers.kalman.cv_initiate`)."""
        k = len(z)
        x = np.zeros((k, 6))
        x[:, CV_MEASURED] = z
        P = np.zeros((k, 36))
        P[:, ::7] = (self._sigma_init * z[:, 3:4]) ** 2
        return x, P.reshape(k, 6, 6)

    def predict(self, x: np.ndarray, P: np.ndarray, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """Predict stacked states ``(..., 6)`` by ``dt`` seconds; sizes stay >= 1 px."""
        h = np.maximum(x[..., 5:6], 1.0)
        x, P = cv_predict(x, P, dt, self._sigma_proc * h)
        np.maximum(x[..., 4:6], 1.0, out=x[..., 4:6])
        return x, P

    def predict_inplace(self, x: np.ndarray, P: np.ndarray, dt: float) -> None:
        """:meth:`predict` overwriting ``x (k, 6)`` and ``P (k, 6, 6)`` (C-contiguous)."""
        h = np.maximum(x[:, 5:6], 1.0)
        cv_predict_inplace(x, P, dt, self._sigma_proc * h)
        np.maximum(x[:, 4:6], 1.0, out=x[:, 4:6])

    def innovations(self, pool: TrackPool, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Squared Mahalanobis distances ``(R, N)`` and ``log|S|`` ``(R,)`` of the pool's
        first ``R = max(n, 1)`` rows.

        ``S = C P Cᵀ + R`` with ``R`` at the track's predicted height (as in the update).
        The model keeps ``P`` block-diagonal over ``(x, ẋ)``, ``(y, ẏ)``, ``w``, ``h``
        (:func:`trackers.kalman.cv_update`), so ``S`` is diagonal and
        ``d² = Σ_i Δ_i² / S_ii``.
        """
        n = max(pool.n, 1)
        x, P = pool.x[:n], pool.P[:n]
        s = P.reshape(n, 36)[:, _S_DIAG] + self.measurement_var(x[:, 5:6])  # diag S
        diff = z - x[:, None, CV_MEASURED]  # (R, N, 4)
        terms = diff * (1.0 / s)[:, None, :] * diff
        log_s = np.log(s)
        # Sequential sums over the four components (what a reduction does, in fewer steps).
        d2 = terms[..., 0] + terms[..., 1] + terms[..., 2] + terms[..., 3]
        return d2, log_s[:, 0] + log_s[:, 1] + log_s[:, 2] + log_s[:, 3]

    def gated_innovations(
        self, pool: TrackPool, z: np.ndarray, gate: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`innovations` computed in full only near the gate.

        Returns the same ``log|S| (R,)`` and, for every pair with ``d² <= gate²``, the same
        ``d² (R, N)`` bit for bit; other pairs get a value ``> gate²`` (``inf`` for most).
        The terms ``Δ_i² / S_ii`` are non-negative, so a pair whose horizontal term alone
        exceeds ``gate²`` is beyond the gate: only that term is computed for all pairs, the
        other three for the pairs it lets through. Below ``_GATE_FIRST`` pairs, the dense
        :meth:`innovations` (fewer steps).
        """
        n = max(pool.n, 1)
        if n * len(z) < _GATE_FIRST:
            return self.innovations(pool, z)
        x, P = pool.x[:n], pool.P[:n]
        s = P.reshape(n, 36)[:, _S_DIAG] + self.measurement_var(x[:, 5:6])  # diag S
        inv = 1.0 / s
        centre = x[:, CV_MEASURED]  # (R, 4)
        diff_x = z[:, 0] - centre[:, 0:1]  # (R, N)
        d2 = diff_x * inv[:, 0:1] * diff_x
        at = np.flatnonzero(d2 <= gate * gate)  # flat (pool row, detection)
        r, j = np.divmod(at, len(z))
        flat = flat_view(d2)
        near = flat[at]
        d2.fill(np.inf)
        diff = z[j] - centre[r]  # (k, 4)
        terms = diff * inv[r] * diff
        flat[at] = near + terms[:, 1] + terms[:, 2] + terms[:, 3]
        log_s = np.log(s)
        return d2, log_s[:, 0] + log_s[:, 1] + log_s[:, 2] + log_s[:, 3]


@dataclass(frozen=True)
class PairScores:
    """Scores of one frame, per association option (:class:`trackers.proposal.Options`).

    Attributes
    ----------
    options : Options
        Proposal logits per option ``(K, N, H)`` (the birth last) and the layout.
    loglik : ndarray, shape (K, N, H)
        Log target factor of each option (``p_D N(z; Cx, S) A`` or ``λ_b N_b A_b``).
    """

    options: Options
    loglik: np.ndarray


@dataclass(frozen=True)
class AssociationModel:
    """Proposal and target scores of detection-to-track assignments.

    Parameters are those of :class:`trackers.rbpf.RBPFTracker` of the same names.
    """

    use_position: bool = True
    use_appearance: bool = True
    spatial_score: str = "paper"
    beta: float = 1.0
    gamma: float = 60.0
    gate: float = 8.0
    birth_distance: float = 4.0
    birth_appearance: float = 0.7
    p_detect: float = 0.5
    birth_prior: float = 20.0

    def scores(
        self,
        state: ParticleTracks,
        z: np.ndarray,
        feats: np.ndarray | None,
        motion: MotionModel,
        order: np.ndarray,
    ) -> PairScores:
        """Score every association option of every hypothesis.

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
        order : ndarray, shape (N,), int64
            Draw order of the detections.

        Notes
        -----
        What depends on a track only (gating, spatial scores, appearance distances) is
        computed once per pool row, then gathered per option: a detection's options are the
        track slots it may join in some hypothesis, and a birth.
        """
        pool, ref = state.pool, state.ref
        n_h, n_slots = ref.shape
        n_det = len(z)
        appearance = self.use_appearance and feats is not None and pool.dim > 0
        position = self.use_position or not appearance  # no features: position alone
        alive = ref >= 0
        if position:
            d2, logdet = motion.gated_innovations(pool, z, self.gate)  # per pool row
            ok_row = np.empty((len(d2) + 1, n_det), bool)  # the last row: no track (ref -1)
            np.less_equal(d2, self.gate**2, out=ok_row[:-1])
            ok_row[-1] = False
            possible = ok_row[ref]  # (H, C, N)
        else:
            possible = np.repeat(alive[..., None], n_det, axis=2)
        cand = np.logical_or.reduce(possible, axis=0)
        slot = option_slots(cand[:, order], n_slots)  # (N, K)
        # Pool row of each (option, draw position, hypothesis); -1: padding, birth, no track.
        ref_ext = np.empty((n_slots + 1, n_h), np.int64)  # slots (and a free one) first
        ref_ext[:n_slots] = ref.T
        ref_ext[n_slots] = -1
        opt_row = ref_ext[slot.T]  # (K, N, H)
        row = np.maximum(opt_row, 0)
        det = order[:, None]
        pair = row * n_det + det  # flat (pool row, detection) of each option
        if position:
            d2_opt = d2.ravel()[pair]  # (K, N, H); > gate² where not valid
            valid = (opt_row >= 0) & (d2_opt <= self.gate**2)
            d2_ld = d2_opt + logdet[row]  # d² + log|S|
            log_var_b = np.log(2.0 * motion.measurement_var(z[order, 3:4]))  # a birth's S = 2R
            # birth d² + log|S|, (N, 1) in draw order
            d2_ld_b = self.birth_distance**2 + (
                log_var_b[:, 0:1] + log_var_b[:, 1:2] + log_var_b[:, 2:3] + log_var_b[:, 3:4]
            )
            if self.spatial_score == "gaussian":
                logit = np.multiply(-0.5 * self.beta, d2_ld)
                birth_logit = (-0.5 * self.beta) * d2_ld_b
            else:  # the paper's softmin over the Mahalanobis distance
                logit = np.multiply(-self.beta, np.sqrt(d2_opt))
                birth_logit = np.full((n_det, 1), -self.beta * self.birth_distance)
            loglik = np.subtract(np.log(self.p_detect), 0.5 * (d2_ld + 4 * _LOG_2PI))
            birth_ll = np.log(self.birth_prior) - 0.5 * (d2_ld_b + 4 * _LOG_2PI)
        else:
            valid = opt_row >= 0
            logit = np.zeros(valid.shape)
            loglik = np.full(valid.shape, np.log(self.p_detect))
            birth_logit = np.zeros((n_det, 1))
            birth_ll = np.full((n_det, 1), np.log(self.birth_prior))
        if appearance:
            app, app_birth = self._appearance(pool, pair, feats, valid)
            logit += app
            loglik += app
            birth_logit = birth_logit + app_birth
            birth_ll = birth_ll + app_birth
        logit[~valid] = -np.inf
        logit[-1] = birth_logit
        loglik[-1] = birth_ll
        return PairScores(Options(order, slot, logit, possible), loglik)

    def _appearance(
        self,
        pool: TrackPool,
        pair: np.ndarray,
        feats: np.ndarray,
        valid: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray | float]:
        """Log appearance factors of every option ``(K, N, H)`` and of a birth ``(N, H)``.

        With position on, the factor is the paper's softmin over the detection's candidate
        tracks, ``exp(-γ d_A) / Σ_candidates exp(-γ d_A)``, and a birth gets the neutral
        ``1 / K`` (``K`` candidates): appearance decides *which* nearby track a detection
        joins while the spatial score decides whether it starts a new one (a gallery's
        distance depends on how many features it has averaged, so an absolute appearance
        threshold would turn young tracks away). Appearance-only trackers compare
        ``exp(-γ d_A)`` with the birth score ``exp(-γ τ_A)`` instead.

        A detection with a single candidate gets the factor 1 whatever the distance, so
        distances are computed for detections with several candidates only, once per
        (pool row, detection).

        Parameters
        ----------
        pool : TrackPool
        pair : ndarray, shape (K, N, H), int64
            Flat (pool row, detection) index ``row * N + detection`` of each option (its
            pool row anything where not ``valid``).
        feats : ndarray, shape (N, D)
        valid : ndarray, shape (K, N, H), bool
            Options that are candidate tracks.
        """
        need = np.zeros((max(pool.n, 1), len(feats)), bool)  # (pool row, detection) pairs
        if not self.use_position:
            flat_view(need)[pair[valid]] = True
            dist = closest_bin_distance(pool, feats, need, self.birth_appearance)
            return (-self.gamma) * dist.ravel()[pair], -self.gamma * self.birth_appearance
        n_cand = np.add.reduce(valid, axis=0)  # (N, H)
        multi = valid & (n_cand > 1)
        if not np.count_nonzero(multi):  # no detection has two candidates: all factors 1
            return 0.0, 0.0
        flat_view(need)[pair[multi]] = True
        dist = closest_bin_distance(pool, feats, need, self.birth_appearance)
        score = np.where(multi, (-self.gamma) * dist.ravel()[pair], -np.inf)
        top = np.maximum.reduce(score, axis=0, initial=-1e300)
        total = np.add.reduce(np.exp(score - top), axis=0)
        norm = np.log(np.maximum(total, 1e-300)) + top  # (N, H)
        return np.where(multi, score - norm, 0.0), -np.log(np.maximum(n_cand, 1))


def closest_bin_distance(
    pool: TrackPool, feats: np.ndarray, pairs: np.ndarray, neutral: float
) -> np.ndarray:
    """Distance from each detection to each pool track's closest non-empty bin.

    Parameters
    ----------
    pool : TrackPool
    feats : ndarray, shape (N, D)
    pairs : ndarray, shape (R, N), bool
        (pool row, detection) pairs to compute.
    neutral : float
        Distance given to tracks without any feature.

    Returns
    -------
    ndarray, shape (R, N)
        As :func:`trackers.gallery.min_bin_distance` on ``pairs`` (``inf`` elsewhere), with
        the bins' squared norms taken from ``pool.bin_sq``.
    """
    out = np.empty(pairs.shape)
    out.fill(np.inf)
    r, j = nonzero(pairs)
    if len(r) == 0:
        return out
    bins = pool.bins(r)  # (k, L, D)
    f = feats[j]  # (k, D)
    # Bins first, (L, k): the minimum over bins is then a cheap elementwise step.
    d2 = np.add(pool.bin_sq[r].T, np.add.reduce(f * f, axis=1), order="C")
    d2 -= 2 * np.einsum("kld,kd->lk", bins, f)
    best = np.minimum.reduce(d2, axis=0)  # empty bins have ‖η‖² = inf
    no_bin = np.isinf(best)
    if no_bin.any():
        r_no = r[no_bin]
        dm = ((pool.gal[r_no, -1] - f[no_bin]) ** 2).sum(-1)
        best[no_bin] = np.where(pool.gal_n[r_no, -1] > 0, dm, neutral**2)
    out[r, j] = np.sqrt(np.maximum(best, 0.0))
    return out
