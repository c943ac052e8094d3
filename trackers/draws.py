"""Exclusive association draws: inverse-CDF draws over options, and the redraws that make
drawing all detections at once equal to drawing them one at a time.

A frame's options (:class:`trackers.proposal.Options`) are drawn for all particles and
detections in one vectorized step as if no track were taken. Detection ``i`` can only see a
track taken by an earlier detection that offers the same slot; :func:`resolve_taken` finds
the first draw where that happened and redraws from there, with the taken tracks masked,
only the detections that share slots — one at a time when they are few, else in
dependency levels (:func:`draw_levels`) whose detections share no slot and are redrawn
together. Every number is the one a detection-by-detection draw gives.
"""

from __future__ import annotations

import numpy as np

from trackers.arrays import nonzero

_SEQUENTIAL = 12  # redraw at most this many positions one at a time, more by levels
_SMALL_DRAW = 256  # draws of at most this many (position, particle) columns: plain exp and
# accumulate (fewer calls); beyond, exp on finite logits and a running sum per option


def draw(lg: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inverse-CDF draws from softmax over the first axis of ``lg (K, M, n_p)`` with
    uniforms ``u (M, n_p)``: the maxima ``(M, n_p)``, the CDFs of ``exp(lg - max)``
    ``(K, M, n_p)`` and the drawn options ``(M, n_p)``.

    Beyond ``_SMALL_DRAW`` columns, the same numbers in fewer element operations: ``exp``
    only where ``lg`` is finite (``exp(-inf) = 0``), the running sum one option at a time
    (a strided accumulate is slower), and the first option reaching ``u`` times the total
    as the count of options below it (the CDF is non-decreasing; a strided ``argmax`` is
    slower).
    """
    top = np.maximum.reduce(lg, axis=0)
    shifted = lg - top
    if shifted[0].size <= _SMALL_DRAW:
        cdf = np.add.accumulate(np.exp(shifted), axis=0)
        return top, cdf, (cdf >= u * cdf[-1]).argmax(axis=0)
    cdf = np.zeros(lg.shape)
    np.exp(shifted, out=cdf, where=shifted > -np.inf)
    for k in range(1, len(cdf)):
        np.add(cdf[k - 1], cdf[k], out=cdf[k])
    return top, cdf, np.add.reduce(cdf < u * cdf[-1], axis=0)


def no_zero_pick(cdf: np.ndarray, pick: np.ndarray) -> None:
    """With ``u = 0`` the first option is drawn even at zero probability: draw the last
    option (the birth) instead, in place."""
    n_opt, m, n_p = cdf.shape
    zero = cdf[pick, np.arange(m)[:, None], np.arange(n_p)] == 0
    pick[zero] = n_opt - 1


def resolve_taken(
    slot: np.ndarray,
    n_t: int,
    lg_all: np.ndarray,
    u: np.ndarray,
    out: tuple[np.ndarray, np.ndarray, np.ndarray],
    check_zero: bool,
) -> None:
    """Turn draws made as if no track were taken into the sequential exclusive draws.

    Every position from the first one where, in some particle, an earlier draw took one of
    its options is redrawn (where a particle is affected) with the taken tracks masked: one
    at a time in draw order when few positions share slots (at most ``_SEQUENTIAL``),
    else level by level of :func:`draw_levels`, all positions of a level at once.

    Parameters
    ----------
    slot : ndarray, shape (N, K), int64
        Options of each draw position (:attr:`trackers.proposal.Options.slot`).
    n_t : int
        Number of slots ``T``.
    lg_all : ndarray, shape (K, N, n_p)
        Logits of each option per particle.
    u : ndarray, shape (N, n_p)
        The uniforms of the draws.
    out : tuple of ndarray
        ``(top, total, pick)`` of the draws, each ``(N, n_p)`` (:func:`draw`), updated in
        place.
    check_zero : bool
        Some uniform is exactly 0 (see :func:`no_zero_pick`).
    """
    n_d = len(slot)
    src_pos, src_col, dst_pos = _slot_chains(slot, n_t)
    first = _first_taken(src_pos, src_col, dst_pos, out[2], n_d)
    if first == n_d:
        return
    involved = np.zeros(n_d, bool)  # positions sharing a slot with another, from first
    involved[src_pos] = involved[dst_pos] = True
    involved = involved[first:].nonzero()[0] + first
    if len(involved) <= _SEQUENTIAL:
        _redraw_sequential(slot, n_t, first, involved, lg_all, u, out, check_zero)
    else:
        level = _levels(src_pos, dst_pos, n_d)
        _redraw_levels(slot, n_t, level, lg_all, u, out, check_zero)


def _slot_chains(slot: np.ndarray, n_t: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Consecutive holders of each slot among the draw positions' options.

    ``slot (N, K)`` as in :attr:`Options.slot`. Returns, for each pair of consecutive
    positions offering one slot (position ``src_pos`` at column ``src_col`` of ``slot``,
    then ``dst_pos > src_pos``), the three ``(E,)`` int64 arrays.
    """
    pos, col = nonzero((slot >= 0) & (slot < n_t))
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
            lg = lg_all[:, i] + masked
            if np.count_nonzero(lg != lg_all[:, i]):  # some possible option was taken
                t, c, k = draw(lg[:, None], u[i : i + 1])
                if check_zero:
                    no_zero_pick(c, k)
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
    """Redraw positions ``at (m,)`` where some particle has seen a possible option taken,
    in place.

    ``masked (K, m, n_p)`` holds 0 or ``-inf`` per option and particle; ``out`` is the
    ``(top, total, pick)`` of :func:`resolve_taken`, each ``(N, n_p)``. A position where
    no particle lost a finite option keeps its draw (a redraw would give the same numbers).
    """
    lg = lg_all[:, at]
    lg_masked = lg + masked
    need = np.logical_or.reduce(lg_masked != lg, axis=(0, 2)).nonzero()[0]
    if not len(need):
        return
    sel = at[need]
    t, c, k = draw(lg_masked[:, need], u[sel])
    if check_zero:
        no_zero_pick(c, k)
    top, total, pick = out
    top[sel], total[sel], pick[sel] = t, c[-1], k
