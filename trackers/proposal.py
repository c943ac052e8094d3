"""Sampling data associations for many particles at once, and particle resampling.

An association of one frame assigns each detection either to one of the particle's tracks
(each track takes at most one detection) or to a new track (a birth). The proposal visits
the detections in a fixed order and draws each one's assignment, by inverse CDF with its own
uniform, from a softmax over its candidate tracks still free plus a "birth" option.

A frame's choices are laid out as :class:`Options` (each detection's candidate slots, a
birth last, options on the leading axis). All particles and detections are drawn in one
vectorized step as if no track were taken. Only detections sharing a candidate slot with an
earlier one can see a track taken; they are redrawn with the taken tracks masked
(:mod:`trackers.draws`), which gives exactly the sequential draws.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from trackers.arrays import nonzero
from trackers.draws import draw_shared, no_zero_pick, resolve_taken


@dataclass(frozen=True)
class Options:
    """One frame's association options, by draw position ``i`` (detection ``order[i]``).

    Attributes
    ----------
    order : ndarray, shape (N,), int64
        Detections in draw order.
    slot : ndarray, shape (N, K), int64
        Options of each draw position: its candidate track slots (ascending), padding
        ``T``, then the birth ``-1`` (last column).
    logit : ndarray, shape (K, N, H)
        Unnormalized log-proposal of each option under each hypothesis (``-inf`` for
        impossible ones; options first, so reductions over them are cheap).
    possible : ndarray, shape (H, T, N), bool
        Possible (hypothesis, slot, detection) pairs, by detection index.
    """

    order: np.ndarray
    slot: np.ndarray
    logit: np.ndarray
    possible: np.ndarray


def option_slots(cand: np.ndarray, n_t: int) -> np.ndarray:
    """Each detection's options ``(N, K)``: its candidate slots (ascending), padding ``n_t``
    up to the most candidates of any detection, then the birth ``-1``.

    Parameters
    ----------
    cand : ndarray, shape (T, N), bool
        Candidate (slot, detection) pairs, detections in the order wanted.
    n_t : int
        Number of slots ``T``.
    """
    n_cand = np.add.reduce(cand, axis=0)
    width = int(np.maximum.reduce(n_cand, initial=0))
    col = np.empty((cand.shape[1], width + 1), np.int64)
    col[:, :width] = n_t
    col[:, width] = -1
    if width:
        det, t = nonzero(cand.T)  # by detection, slots ascending
        start = np.add.accumulate(n_cand) - n_cand  # first pair of each detection
        col[det, np.arange(len(det)) - start[det]] = t
    return col


def options_from_logits(logits: np.ndarray, birth_logits: np.ndarray, order: np.ndarray) -> Options:
    """:class:`Options` from dense logits ``(H, T, N)`` and birth logits ``(H, N)``."""
    n_h, n_t, n_d = logits.shape
    order = np.asarray(order, np.int64)
    possible = np.isfinite(logits)
    cand = np.logical_or.reduce(possible, axis=0)
    slot = option_slots(cand[:, order], n_t)
    ext = np.concatenate([logits, np.full((n_h, 1, n_d), -np.inf), birth_logits[:, None]], 1)
    logit = ext.transpose(1, 2, 0)[slot.T, order]  # (K, N, H)
    return Options(order, slot, logit, possible)


def sample_assignments(
    logits: np.ndarray,
    birth_logits: np.ndarray,
    order: np.ndarray,
    rng: np.random.Generator,
    rows: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Draw one exclusive association per particle.

    Detection ``order[i]`` chooses, by inverse CDF with its own uniform, from a softmax over
    its candidate tracks not taken by ``order[:i]`` (ascending slot order) and a birth.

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
    assign, log_q, _ = sample_options(options_from_logits(logits, birth_logits, order), rng, rows)
    return assign, log_q


def sample_options(
    opts: Options, rng: np.random.Generator, rows: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`sample_assignments` on prepared options; also returns the drawn options.

    Returns
    -------
    assign : ndarray, shape (n_p, N), int64
        Track slot of each detection (by detection index), -1 for a birth.
    log_q : ndarray, shape (n_p,)
    pick : ndarray, shape (N, n_p), int64
        Drawn option (column of ``opts.slot``) per draw position and particle.

    Notes
    -----
    All detections are first drawn at once as if no track were taken. A detection none of
    whose options (in any particle) was taken by an earlier one keeps that draw, exactly.
    The others are redrawn with the taken tracks masked (:func:`trackers.draws.resolve_taken`),
    which gives the same numbers as redrawing one detection at a time in draw order.
    """
    n_opt, n_d, n_h = opts.logit.shape
    n_t = opts.possible.shape[1]
    rows_h = np.arange(n_h) if rows is None else np.asarray(rows, np.int64)
    n_p = len(rows_h)
    if n_d == 0:
        return np.full((n_p, 0), -1, np.int64), np.zeros(n_p), np.zeros((0, n_p), np.int64)
    u = rng.random((n_d, n_p))  # row i: one uniform per particle for detection order[i]
    lg_all = opts.logit[:, :, rows_h]  # (K, N, n_p)
    write = opts.slot.reshape(-1)  # flat option slots: -1 a birth, n_t padding
    offset = n_opt * np.arange(n_d)[:, None]
    check_zero = np.count_nonzero(u) < u.size
    top, cdf, pick = draw_shared(opts.logit, rows_h, u)
    total = cdf[-1]  # (a view; redraws below overwrite it)
    if check_zero:
        no_zero_pick(cdf, pick)
    resolve_taken(opts.slot, n_t, lg_all, u, (top, total, pick), check_zero)
    chosen = write[pick + offset]  # (N, n_p): drawn track, or -1 for a birth
    at_pick = pick * (n_d * n_p) + _flat_index(n_d, n_p)
    lp = lg_all.reshape(-1)[at_pick] - top - np.log(total)  # (N, n_p)
    assign = np.empty((n_p, n_d), np.int64)
    assign[:, opts.order] = chosen.T
    return assign, np.add.reduce(lp, axis=0), pick


@lru_cache(maxsize=64)
def _flat_index(n: int, m: int) -> np.ndarray:
    """``arange(n * m).reshape(n, m)`` (read-only, cached)."""
    out = np.arange(n * m).reshape(n, m)
    out.setflags(write=False)
    return out


def normalized_weights(log_w: np.ndarray) -> np.ndarray:
    """Normalized particle weights ``(n_p,)`` from log-weights ``(n_p,)``."""
    w = np.exp(log_w - np.maximum.reduce(log_w))
    return w / np.add.reduce(w)


def effective_sample_size(weights: np.ndarray) -> float:
    """``1 / Σ w²`` of normalized weights."""
    return float(1.0 / np.add.reduce(weights * weights))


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
        Current hypothesis each new one extends (new hypotheses numbered in order of their
        first particle).
    new_rows : ndarray, shape (n_p,), int64
        New hypothesis of each particle.
    new_assign : ndarray, shape (H', N), int64
        The association each new hypothesis applies.
    """
    keys = np.empty((len(rows), assign.shape[1] + 1), np.int64)  # (hypothesis, choices)
    keys[:, 0] = rows
    keys[:, 1:] = assign
    flat, width = keys.tobytes(), keys.shape[1] * 8
    seen: dict[bytes, int] = {}
    first_l: list[int] = []
    inverse = []
    for p in range(len(rows)):
        h = seen.setdefault(flat[p * width : (p + 1) * width], len(first_l))
        if h == len(first_l):
            first_l.append(p)
        inverse.append(h)
    first = np.array(first_l, np.int64)
    return rows[first], np.array(inverse, np.int64), assign[first]
