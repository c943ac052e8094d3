"""Sampling data associations for many particles at once, and particle resampling.

An association of one frame assigns each detection either to one of the particle's tracks
(each track takes at most one detection) or to a new track (a birth). The proposal visits
the detections in a fixed order and draws each one's assignment from a softmax over the
tracks still free plus a "birth" option. All particles are sampled in one vectorized step
per detection, and all detections that share no candidate track with another in one step.
"""

from __future__ import annotations

import numpy as np


def sample_assignments(
    logits: np.ndarray,
    birth_logits: np.ndarray,
    order: np.ndarray,
    rng: np.random.Generator,
    rows: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Draw one exclusive association per particle.

    Parameters
    ----------
    logits : ndarray, shape (H, T, N)
        Unnormalized log-proposal of detection ``j`` going to track ``t`` under hypothesis
        ``h``; ``-inf`` for impossible pairs (dead slots, gated out).
    birth_logits : ndarray, shape (H, N)
        Log-proposal of detection ``j`` starting a new track.
    order : ndarray, shape (N,), int64
        Order in which detections choose (e.g. by decreasing score).
    rng : numpy.random.Generator
    rows : ndarray, shape (n_p,), int64, optional
        Hypothesis of each particle (particles sharing one are sampled independently);
        default one particle per hypothesis.

    Returns
    -------
    assign : ndarray, shape (n_p, N), int64
        Track slot of each detection, -1 for a birth.
    log_q : ndarray, shape (n_p,)
        Log-probability of the drawn association under the proposal.
    """
    n_h, _, n_d = logits.shape
    rows_h = np.arange(n_h) if rows is None else np.asarray(rows, np.int64)
    n_p = len(rows_h)
    assign = np.full((n_p, n_d), -1, np.int64)
    log_q = np.zeros(n_p)
    if n_d == 0:
        return assign, log_q
    order = np.asarray(order, np.int64)
    u = np.empty((n_p, n_d))
    u[:, order] = rng.random((n_d, n_p)).T  # one uniform per (particle, detection)
    birth = birth_logits[rows_h]  # (n_p, N)
    # Detections whose candidate tracks no other detection can take are independent of the
    # order: draw them all at once. The rest go one at a time, excluding taken tracks.
    cand = np.isfinite(logits).any(axis=0)  # (T, N)
    contested = cand.sum(axis=1) > 1
    coupled = (cand & contested[:, None]).any(axis=0)
    free = np.flatnonzero(~coupled)
    if len(free):
        # Compact each free detection's options to its candidate tracks (few, after gating).
        n_cand = cand[:, free].sum(axis=0)
        width = int(n_cand.max()) if len(n_cand) else 0
        slot_of = np.argsort(~cand[:, free], axis=0, kind="stable")[:width].T  # (M, width)
        valid = np.arange(width)[None, :] < n_cand[:, None]
        lg = logits[rows_h[:, None, None], slot_of[None], free[None, :, None]]  # (n_p, M, w)
        lg = np.where(valid[None], lg, -np.inf)
        lg = np.concatenate([lg, birth[:, free, None]], axis=2).transpose(0, 2, 1)
        k, lp = _draw(lg, u[:, free])
        track = (
            np.take_along_axis(
                np.broadcast_to(slot_of[None], (n_p, *slot_of.shape)),
                np.minimum(k, max(width - 1, 0))[..., None],
                axis=2,
            )[..., 0]
            if width
            else np.zeros_like(k)
        )
        assign[:, free] = np.where(k < width, track, -1)
        log_q += lp.sum(axis=1)
    seq = order[coupled[order]]
    if len(seq) == 0:
        return assign, log_q
    # The coupled detections compete only for the union of their candidate tracks.
    cols = np.flatnonzero(cand[:, seq].any(axis=1))
    n_c = len(cols)
    sub = logits[:, cols, :]  # (H, K, N)
    taken = np.zeros((n_p, n_c), dtype=bool)
    prow = np.arange(n_p)
    lg = np.empty((n_p, n_c + 1))
    for j in seq.tolist():
        np.copyto(lg[:, :n_c], sub[rows_h, :, j])
        lg[:, :n_c][taken] = -np.inf
        lg[:, n_c] = birth[:, j]
        top = lg.max(axis=1)
        prob = np.exp(lg - top[:, None])
        cdf = np.cumsum(prob, axis=1)
        total = cdf[:, -1]
        k = np.minimum((cdf < (u[:, j] * total)[:, None]).sum(axis=1), n_c)
        k = np.where(prob[prow, k] > 0, k, n_c)
        log_q += lg[prow, k] - top - np.log(total)
        is_track = k < n_c
        taken[prow[is_track], k[is_track]] = True
        assign[:, j] = np.where(is_track, cols[np.minimum(k, n_c - 1)], -1)
    return assign, log_q


def _draw(lg: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inverse-CDF draws from softmax(lg) along axis 1.

    Parameters
    ----------
    lg : ndarray, shape (n, K, M)
        Logits of K options for M independent choices; the last option must be finite.
    u : ndarray, shape (n, M)
        Uniforms in [0, 1).

    Returns
    -------
    k : ndarray, shape (n, M), int64
        Chosen option.
    log_prob : ndarray, shape (n, M)
        Its log-probability.
    """
    top = lg.max(axis=1, keepdims=True)
    prob = np.exp(lg - top)
    cdf = np.cumsum(prob, axis=1)
    total = cdf[:, -1, :]
    last = lg.shape[1] - 1
    k = np.minimum((cdf < (u * total)[:, None, :]).sum(axis=1), last)
    chosen = np.take_along_axis(prob, k[:, None, :], axis=1)[:, 0, :]
    # Never land on a zero-probability option through rounding at the CDF's edge.
    k = np.where(chosen > 0, k, last)
    lk = np.take_along_axis(lg, k[:, None, :], axis=1)[:, 0, :]
    return k, lk - top[:, 0, :] - np.log(total)


def normalized_weights(log_w: np.ndarray) -> np.ndarray:
    """Normalized particle weights ``(n_p,)`` from log-weights ``(n_p,)``."""
    w = np.exp(log_w - log_w.max())
    return w / w.sum()


def effective_sample_size(weights: np.ndarray) -> float:
    """``1 / Σ w²`` of normalized weights."""
    return float(1.0 / np.sum(np.square(weights)))


def systematic_resample(weights: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Ancestor indices ``(n,)`` by systematic resampling of normalized ``weights (n,)``."""
    n = len(weights)
    positions = (rng.random() + np.arange(n)) / n
    cdf = np.cumsum(weights)
    cdf[-1] = 1.0
    return np.searchsorted(cdf, positions, side="right").astype(np.int64)


def branch(rows: np.ndarray, assign: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Group particles by (hypothesis, drawn association) into the next hypotheses.

    Parameters
    ----------
    rows : ndarray, shape (n_p,), int64
        Current hypothesis of each particle.
    assign : ndarray, shape (n_p, N), int64
        Drawn associations.

    Returns
    -------
    parent : ndarray, shape (H',), int64
        Current hypothesis each new one extends.
    new_rows : ndarray, shape (n_p,), int64
        New hypothesis of each particle.
    new_assign : ndarray, shape (H', N), int64
        The association each new hypothesis applies.
    """
    key = np.ascontiguousarray(np.column_stack([rows, assign]).astype(np.int64))
    flat = key.view(np.dtype((np.void, 8 * key.shape[1]))).reshape(-1)
    _, first, inverse = np.unique(flat, return_index=True, return_inverse=True)
    return rows[first], inverse.reshape(-1).astype(np.int64), assign[first]
