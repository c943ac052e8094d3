"""Sampling data associations for many particles at once, and particle resampling.

An association of one frame assigns each detection either to one of the particle's tracks
(each track takes at most one detection) or to a new track (a birth). The proposal visits
the detections in a fixed order and draws each one's assignment, by inverse CDF with its own
uniform, from a softmax over its candidate tracks still free plus a "birth" option.

A frame's choices are laid out as :class:`Options` (each detection's candidate slots, a
birth last, options on the leading axis). All particles and detections are drawn in one
vectorized step as if no track were taken. Only detections sharing a candidate slot with an
earlier one can see a track taken; they are redrawn with the taken tracks masked, in
dependency levels (:func:`draw_levels`) — all the detections of a level at once — which
gives exactly the sequential draws.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

_SEQUENTIAL = 12  # redraw at most this many positions one at a time, more by levels
_SMALL_DRAW = 256  # draws of at most this many (position, particle) columns: plain exp and
# accumulate (fewer calls); beyond, exp on finite logits and a running sum per option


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
        det, t = cand.T.nonzero()  # by detection, slots ascending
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
    The others are redrawn with the taken tracks masked, level by level of
    :func:`draw_levels`: a level's draws depend only on lower levels, so one vectorized
    redraw per level (of its positions where some particle is affected) gives the same
    numbers as redrawing one detection at a time in draw order.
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
    top, cdf, pick = _draw(lg_all, u)
    total = cdf[-1]  # (a view; redraws below overwrite it)
    if check_zero:
        _no_zero_pick(cdf, pick)
    src_pos, src_col, dst_pos = _slot_chains(opts.slot, n_t)
    first = _first_taken(src_pos, src_col, dst_pos, pick, n_d)
    if first < n_d:
        involved = np.zeros(n_d, bool)  # positions sharing a slot with another, from first
        involved[src_pos] = involved[dst_pos] = True
        involved = involved[first:].nonzero()[0] + first
        out = (top, total, pick)
        if len(involved) <= _SEQUENTIAL:
            _redraw_sequential(opts.slot, n_t, first, involved, lg_all, u, out, check_zero)
        else:
            level = _levels(src_pos, dst_pos, n_d)
            _redraw_levels(opts.slot, n_t, level, lg_all, u, out, check_zero)
    chosen = write[pick + offset]  # (N, n_p): drawn track, or -1 for a birth
    at_pick = pick * (n_d * n_p) + _flat_index(n_d, n_p)
    lp = lg_all.reshape(-1)[at_pick] - top - np.log(total)  # (N, n_p)
    assign = np.empty((n_p, n_d), np.int64)
    assign[:, opts.order] = chosen.T
    return assign, np.add.reduce(lp, axis=0), pick


def _slot_chains(slot: np.ndarray, n_t: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Consecutive holders of each slot among the draw positions' options.

    ``slot (N, K)`` as in :attr:`Options.slot`. Returns, for each pair of consecutive
    positions offering one slot (position ``src_pos`` at column ``src_col`` of ``slot``,
    then ``dst_pos > src_pos``), the three ``(E,)`` int64 arrays.
    """
    pos, col = ((slot >= 0) & (slot < n_t)).nonzero()
    held = slot[pos, col]
    srt = (held * len(slot) + pos).argsort(kind="stable")  # by slot, then position
    held, pos, col = held[srt], pos[srt], col[srt]
    chain = (held[1:] == held[:-1]).nonzero()[0]
    return pos[chain], col[chain], pos[chain + 1]


def _first_taken(
    src_pos: np.ndarray, src_col: np.ndarray, dst_pos: np.ndarray, pick: np.ndarray, n_d: int
) -> int:
    """First draw position where, in some particle, a track drawn earlier is an option
    (``n_d`` if none): the next holder of a slot some draw ``pick (N, n_p)`` took at a
    chain source of :func:`_slot_chains`.

    Before it, the draws made as if no track were taken are already the sequential ones.
    """
    if not len(src_pos):
        return n_d
    taken = np.logical_or.reduce(pick[src_pos] == src_col[:, None], axis=1)
    return int(np.minimum.reduce(dst_pos[taken], initial=n_d))


def _redraw_sequential(
    slot: np.ndarray,
    n_t: int,
    first: int,
    positions: np.ndarray,
    lg_all: np.ndarray,
    u: np.ndarray,
    out: tuple[np.ndarray, np.ndarray, np.ndarray],
    check_zero: bool,
) -> None:
    """:func:`_redraw_levels` one position at a time, for few positions: the positions
    ``positions (m,)`` (ascending, from ``first``) that share a slot with another, in draw
    order; the draws before ``first`` are final."""
    n_opt, _, n_p = lg_all.shape
    read = slot.T.copy()  # (K, N) penalty row read by each option: row n_t is
    read[read < 0] = n_t  # never set, for padding and birth
    write = slot.reshape(-1)  # row set by a draw: its slot, -1 (last row) for a birth
    top, total, pick = out
    penalty = np.zeros((n_t + 2, n_p))  # 0 or -inf per (track, particle)
    prow = np.arange(n_p)
    penalty[write[pick[:first] + n_opt * np.arange(first)[:, None]], prow] = -np.inf
    for i in positions.tolist():
        masked = penalty[read[:, i]]  # (K, n_p)
        if np.count_nonzero(masked):
            t, c, k = _draw((lg_all[:, i] + masked)[:, None], u[i : i + 1])
            if check_zero:
                _no_zero_pick(c, k)
            top[i], total[i], pick[i] = t[0], c[-1, 0], k[0]
        penalty[write[pick[i] + n_opt * i], prow] = -np.inf


def _levels(src: np.ndarray, dst: np.ndarray, n_d: int) -> np.ndarray:
    """Longest-path levels ``(N,)`` of positions under the edges ``src -> dst`` (``E,``)."""
    level = np.zeros(n_d, np.int64)
    if not len(src):
        return level
    srt = dst.argsort(kind="stable")
    src, dst = src[srt], dst[srt]
    first = np.concatenate(([0], (dst[1:] != dst[:-1]).nonzero()[0] + 1))
    dst = dst[first]
    while True:
        step = np.maximum.reduceat(level[src] + 1, first)
        if not np.count_nonzero(step > level[dst]):
            return level
        np.maximum(level[dst], step, out=step)
        level[dst] = step


def _redraw_levels(
    slot: np.ndarray,
    n_t: int,
    level: np.ndarray,
    lg_all: np.ndarray,
    u: np.ndarray,
    out: tuple[np.ndarray, np.ndarray, np.ndarray],
    check_zero: bool,
) -> None:
    """Redraw, level by level (:func:`draw_levels`), the positions whose options earlier
    draws took, with those masked; updates ``out = (top, total, pick)`` (each
    ``(N, n_p)``) in place. ``slot (N, K)`` as in :attr:`Options.slot`, ``level (N,)``,
    ``lg_all (K, N, n_p)`` the logits per particle, ``u (N, n_p)`` the uniforms."""
    n_opt, _, n_p = lg_all.shape
    by_level = level.argsort(kind="stable")
    ends = np.add.accumulate(np.bincount(level)).tolist()
    read = slot.T.copy()  # (K, N) penalty row read by each option: row n_t is
    read[read < 0] = n_t  # never set, for padding and birth
    write = slot.reshape(-1)  # row set by a draw: its slot, -1 (last row) for a birth
    penalty = np.zeros((n_t + 2, n_p))  # 0 or -inf per (track, particle)
    prow = np.arange(n_p)
    pick = out[2]
    for lev, (start, end) in enumerate(zip([0, *ends[:-1]], ends, strict=True)):
        at = by_level[start:end]
        if lev:
            _redraw(lg_all, u, penalty[read[:, at]], at, out, check_zero)
        if end < ends[-1]:
            penalty[write[pick[at] + n_opt * at[:, None]], prow] = -np.inf


def draw_levels(slot: np.ndarray, n_t: int) -> np.ndarray:
    """Dependency level of each draw position, for drawing positions level by level.

    A draw at position ``i`` depends on the draws at earlier positions that share one of
    its candidate slots (they may take it). Level 0: no such position; level ``l``: one
    more than the highest level of the earlier positions sharing a slot with it. Positions
    of one level share no slot, so, once all lower levels are drawn, each sees exactly the
    tracks that the earlier positions took from its own options.

    Parameters
    ----------
    slot : ndarray, shape (N, K), int64
        Options of each draw position (:attr:`Options.slot`: slots, padding ``n_t``, birth
        ``-1``).
    n_t : int
        Number of slots.

    Returns
    -------
    ndarray, shape (N,), int64
    """
    src_pos, _, dst_pos = _slot_chains(slot, n_t)
    return _levels(src_pos, dst_pos, len(slot))


def _redraw(
    lg_all: np.ndarray,
    u: np.ndarray,
    masked: np.ndarray,
    at: np.ndarray,
    out: tuple[np.ndarray, np.ndarray, np.ndarray],
    check_zero: bool,
) -> None:
    """Redraw positions ``at (m,)`` whose options some particle has seen taken, in place.

    ``masked (K, m, n_p)`` holds 0 or ``-inf`` per option and particle; ``out`` is the
    ``(top, total, pick)`` of :func:`sample_options`, each ``(N, n_p)``. A position with
    nothing masked keeps its draw (a redraw would give the same numbers).
    """
    if len(at) == 1:  # (the common case in small scenes, in fewer steps)
        if not np.count_nonzero(masked):
            return
        sel, need = at, slice(None)
    else:
        need = np.logical_or.reduce(masked != 0, axis=(0, 2)).nonzero()[0]
        if not len(need):
            return
        sel = at[need]
    t, c, k = _draw(lg_all[:, sel] + masked[:, need], u[sel])
    if check_zero:
        _no_zero_pick(c, k)
    top, total, pick = out
    top[sel], total[sel], pick[sel] = t, c[-1], k


@lru_cache(maxsize=64)
def _flat_index(n: int, m: int) -> np.ndarray:
    """``arange(n * m).reshape(n, m)`` (read-only, cached)."""
    out = np.arange(n * m).reshape(n, m)
    out.setflags(write=False)
    return out


def _draw(lg: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inverse-CDF draws from softmax over the first axis of ``lg (K, M, n_p)`` with
    uniforms ``u (M, n_p)``: the maxima ``(M, n_p)``, the CDFs of ``exp(lg - max)``
    ``(K, M, n_p)`` and the drawn options ``(M, n_p)``.

    The numbers of ``add.accumulate(exp(lg - max))`` and of the first option whose CDF
    reaches ``u`` times the total, computed with ``exp`` only where ``lg`` is finite
    (``exp(-inf) = 0``) and the running sum one option at a time (a strided accumulate is
    slower) beyond ``_SMALL_DRAW`` columns, and the first option as the count of options
    below (the CDF is non-decreasing).
    """
    top = np.maximum.reduce(lg, axis=0)
    shifted = lg - top
    if shifted[0].size <= _SMALL_DRAW:
        cdf = np.add.accumulate(np.exp(shifted), axis=0)
    else:
        cdf = np.zeros(lg.shape)
        np.exp(shifted, out=cdf, where=shifted > -np.inf)
        for k in range(1, len(cdf)):
            np.add(cdf[k - 1], cdf[k], out=cdf[k])
    pick = np.add.reduce(cdf < u * cdf[-1], axis=0)
    return top, cdf, pick


def _no_zero_pick(cdf: np.ndarray, pick: np.ndarray) -> None:
    """With ``u = 0`` the first option is drawn even at zero probability: draw the last
    option (the birth) instead, in place."""
    n_opt, m, n_p = cdf.shape
    zero = cdf[pick, np.arange(m)[:, None], np.arange(n_p)] == 0
    pick[zero] = n_opt - 1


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
    n_d = assign.shape[1]
    base = int(assign.max(initial=-1)) + 2  # choices + 1 are digits in [0, base)
    if (int(rows.max(initial=0)) + 1) * float(base) ** n_d < 2.0**62:
        key = (assign + 1) @ (base ** np.arange(n_d, dtype=np.int64)) + rows * base**n_d
        seen: dict[int, int] = {}
        first_l: list[int] = []
        inverse = []
        for p, k in enumerate(key.tolist()):
            h = seen.setdefault(k, len(first_l))
            if h == len(first_l):
                first_l.append(p)
            inverse.append(h)
        first = np.array(first_l, np.int64)
        return rows[first], np.array(inverse, np.int64), assign[first]
    # Too many digits for one integer key.
    same = rows[:, None] == rows[None, :]
    same &= np.logical_and.reduce(assign[:, None, :] == assign[None, :, :], axis=2)
    first_of = same.argmax(axis=1)  # first particle with the same choices
    is_first = first_of == np.arange(len(rows))
    first = is_first.nonzero()[0]
    new_rows = (is_first.cumsum() - 1)[first_of]
    return rows[first], new_rows.astype(np.int64, copy=False), assign[first]
