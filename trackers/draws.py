"""Exclusive association draws: inverse-CDF draws over options, and the redraws that make
drawing all detections at once equal to drawing them one at a time.

A frame's options (:class:`trackers.proposal.Options`) are drawn for all particles and
detections in one vectorized step as if no track were taken. Detection ``i`` can only see a
track taken by an earlier detection that offers the same slot; :func:`resolve_taken` finds
the first draw where that happened and redraws from there, with the taken tracks masked,
only the detections that share slots: one at a time when they are few, else all of them at
once, round after round, until every draw saw the tracks its earlier draws took
(usually one round and a check). Every number is the one a detection-by-detection draw
gives.
"""

from __future__ import annotations

import numpy as np

from trackers.arrays import nonzero

_SEQUENTIAL = 6  # redraw at most this many positions one at a time, more in rounds
_SMALL_DRAW = 256  # draws of at most this many (position, particle) columns: plain exp and
# accumulate (fewer calls); beyond, exp on finite logits and a running sum per option


def draw(lg: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Inverse-CDF draws from softmax over the first axis of ``lg (K, M, n_p)`` with
    uniforms ``u (M, n_p)``: the maxima ``(M, n_p)``, the CDFs of ``exp(lg - max)``
    ``(K, M, n_p)`` and the drawn options ``(M, n_p)``.

    Beyond ``_SMALL_DRAW`` columns, the same numbers in fewer element operations (see
    :func:`_cdf`), and the first option reaching ``u`` times the total as the count of
    options below it (the CDF is non-decreasing; a strided ``argmax`` is slower).
    """
    top = np.maximum.reduce(lg, axis=0)
    cdf = _cdf(lg - top)
    if cdf[0].size <= _SMALL_DRAW:
        return top, cdf, (cdf >= u * cdf[-1]).argmax(axis=0)
    return top, cdf, np.add.reduce(cdf < u * cdf[-1], axis=0)


def draw_shared(
    lg: np.ndarray, rows: np.ndarray, u: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`draw` of ``lg[:, :, rows]`` for logits ``lg (K, M, H)`` shared by the
    particles of each hypothesis (``rows (n_p,)``): maxima and CDFs are computed once per
    hypothesis, then given to its particles (the same numbers, fewer operations)."""
    top = np.maximum.reduce(lg, axis=0)
    cdf = _cdf(lg - top)[:, :, rows]
    top = top[:, rows]
    if cdf[0].size <= _SMALL_DRAW:
        return top, cdf, (cdf >= u * cdf[-1]).argmax(axis=0)
    return top, cdf, np.add.reduce(cdf < u * cdf[-1], axis=0)


def _cdf(shifted: np.ndarray) -> np.ndarray:
    """Running sums over the first axis of ``exp(shifted)`` (``shifted <= 0``).

    Beyond ``_SMALL_DRAW`` columns, ``exp`` only where ``shifted`` is finite
    (``exp(-inf) = 0``) and the running sum one option at a time (a strided accumulate is
    slower): the same numbers.
    """
    if shifted[0].size <= _SMALL_DRAW:
        return np.add.accumulate(np.exp(shifted), axis=0)
    cdf = np.zeros(shifted.shape)
    np.exp(shifted, out=cdf, where=shifted > -np.inf)
    for k in range(1, len(cdf)):
        np.add(cdf[k - 1], cdf[k], out=cdf[k])
    return cdf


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
    at a time in draw order when few positions share slots (at most ``_SEQUENTIAL``), else
    all at once in rounds (:func:`_redraw_until_consistent`).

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
    holders = shared_holders(slot, n_t)
    hidden = _hidden(holders, out[2])
    if not len(hidden[0]):
        return  # no draw took a track a later position offers
    pos = holders[0]
    first = int(np.minimum.reduce(pos[hidden[0]]))
    involved = np.zeros(len(slot), bool)  # positions sharing a slot with another, from first
    involved[pos] = True
    involved = involved[first:].nonzero()[0] + first
    if len(involved) <= _SEQUENTIAL:
        _redraw_sequential(slot, n_t, first, involved, lg_all, u, out, check_zero)
    else:
        _redraw_until_consistent(holders, hidden, lg_all, u, out, check_zero)


def shared_holders(slot: np.ndarray, n_t: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The options that can be taken by an earlier draw: every (position, column) of
    ``slot`` offering a track slot that another position offers too.

    Parameters
    ----------
    slot : ndarray, shape (N, K), int64
        Options of each draw position (:attr:`trackers.proposal.Options.slot`).
    n_t : int
        Number of slots ``T``.

    Returns
    -------
    pos, col, start : ndarray, shape (M,), int64
        Position and column of each such option, sorted by slot then position, and the
        index (into these arrays) of the first option of the same slot.
    """
    pos, col = nonzero((slot >= 0) & (slot < n_t))
    held = slot[pos, col]
    srt = (held * len(slot) + pos).argsort(kind="stable")  # by slot, then position
    held, pos, col = held[srt], pos[srt], col[srt]
    head = np.ones(len(held), bool)  # first holder of its slot
    head[1:] = held[1:] != held[:-1]
    last = np.ones(len(held), bool)  # last holder of its slot
    last[:-1] = head[1:]
    keep = ~(head & last)  # a slot one position holds is never taken before it
    pos, col, head = pos[keep], col[keep], head[keep]
    segment = np.add.accumulate(head) - 1
    return pos, col, head.nonzero()[0][segment]


def _hidden(
    holders: tuple[np.ndarray, np.ndarray, np.ndarray], pick: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Options of :func:`shared_holders` that an earlier position took under the draws
    ``pick (N, n_p)``: indices into the holders and particles, ``(h,)`` int64 each."""
    pos, col, start = holders
    drawn = pick[pos] == col[:, None]  # (M, n_p): the option drawn at its own position
    before = drawn.cumsum(axis=0) - drawn  # draws of the option's slot before it (+ offset)
    return nonzero(before > before[start])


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
    """Redraw, one at a time in draw order, the positions ``positions (m,)`` (ascending,
    from ``first``) that share a slot with another, each with the tracks earlier draws took
    masked (few positions: fewer steps than :func:`_redraw_until_consistent`); the draws
    before ``first`` are final. Arguments as in :func:`resolve_taken`."""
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


def _redraw_until_consistent(
    holders: tuple[np.ndarray, np.ndarray, np.ndarray],
    hidden: tuple[np.ndarray, np.ndarray],
    lg_all: np.ndarray,
    u: np.ndarray,
    out: tuple[np.ndarray, np.ndarray, np.ndarray],
    check_zero: bool,
) -> None:
    """Redraw, all at once, every position whose masked logits (the tracks earlier
    positions' current draws took set to ``-inf``) differ from those it was drawn with,
    until none does; updates ``out = (top, total, pick)`` (each ``(N, n_p)``) in place.

    Each round makes at least the first inconsistent position final (the positions before
    it are), so the loop ends after at most ``N`` rounds, and when it ends every position
    was drawn with the tracks its earlier positions took masked: the sequential draws. A
    position whose mask ends up hiding no finite logit keeps its first draw; the others are
    drawn from ``lg + mask`` (0 or ``-inf``), the numbers of the one-at-a-time redraw.
    Usually one round and a check suffice, however long the chains of shared slots are.

    ``holders`` from :func:`shared_holders`, ``hidden`` the options the first draws took
    (:func:`_hidden`); ``lg_all (K, N, n_p)`` the logits per particle, ``u (N, n_p)`` the
    uniforms.
    """
    pos, col, _ = holders
    top, total, pick = out
    first_draw = (top.copy(), total.copy(), pick.copy())
    lg_cur = lg_all  # the logits each position was last drawn with
    pen = np.zeros(lg_all.shape)
    while True:
        hit, prow = hidden
        pen.fill(0.0)
        pen[col[hit], pos[hit], prow] = -np.inf
        lg_new = lg_all + pen
        redo = np.logical_or.reduce(lg_new != lg_cur, axis=(0, 2)).nonzero()[0]
        if not len(redo):
            return
        back = ~np.logical_or.reduce(lg_new[:, redo] != lg_all[:, redo], axis=(0, 2))
        if back.any():  # nothing finite hidden any more: the first draw stands
            at = redo[back]
            top[at], total[at], pick[at] = (a[at] for a in first_draw)
            redo = redo[~back]
        if len(redo):
            t, c, k = draw(lg_new[:, redo], u[redo])
            if check_zero:
                no_zero_pick(c, k)
            top[redo], total[redo], pick[redo] = t, c[-1], k
        lg_cur = lg_new
        hidden = _hidden(holders, pick)
