"""The compiled part of :mod:`simnet.fusion.labels`: the canonical resolution of the label
evidence, written out from its definition, and the merge that keeps the links in canonical
order.

Written in plain Python over NumPy arrays and compiled with Numba (``NUMBA_DISABLE_JIT=1``
runs the same code uncompiled, for debugging). Compiled, the resolution of a node's whole
evidence (campus8: ~10,000 links after 100 s) costs about 0.3 ms, about a
thirtieth of the interpreted incremental resolution it replaces, which had to be
incremental to be affordable at all and still grew with the run.

Keys are local indices ``0..n-1`` into per-key arrays: ``gkey`` (the global id, which
orders keys), ``knode`` (the key's node), ``first`` and ``last`` (its lifetime, s; NaN when
unknown). Links are indices into per-link arrays: ``la`` and ``lb`` (the local keys of the
smaller and the larger global id) and ``cost``.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _before(
    i: int, j: int, cost: np.ndarray, la: np.ndarray, lb: np.ndarray, gkey: np.ndarray
) -> bool:
    """Is link ``i`` before link ``j`` in the order ``(cost, smaller key, larger key)``?"""
    if cost[i] != cost[j]:
        return cost[i] < cost[j]
    if la[i] != la[j]:
        return gkey[la[i]] < gkey[la[j]]
    return gkey[lb[i]] < gkey[lb[j]]


@njit(cache=True)
def merge_order(
    order: np.ndarray,
    new: np.ndarray,
    cost: np.ndarray,
    la: np.ndarray,
    lb: np.ndarray,
    gkey: np.ndarray,
) -> np.ndarray:
    """Merge two lists of link ids, each in canonical order, into one ``(len(order) +
    len(new),)`` (links and keys as in :func:`resolve`)."""
    out = np.empty(len(order) + len(new), np.int64)
    i = j = k = 0
    while i < len(order) and j < len(new):
        if _before(new[j], order[i], cost, la, lb, gkey):
            out[k] = new[j]
            j += 1
        else:
            out[k] = order[i]
            i += 1
        k += 1
    while i < len(order):
        out[k] = order[i]
        i += 1
        k += 1
    while j < len(new):
        out[k] = new[j]
        j += 1
        k += 1
    return out


@njit(cache=True)
def _root(parent: np.ndarray, k: int) -> int:
    root = k
    while parent[root] != root:
        root = parent[root]
    while parent[k] != root:
        nxt = parent[k]
        parent[k] = root
        k = nxt
    return root


@njit(cache=True)
def _clash(
    a: int,
    b: int,
    head: np.ndarray,
    nxt: np.ndarray,
    knode: np.ndarray,
    first: np.ndarray,
    last: np.ndarray,
) -> bool:
    """Do the sets headed ``a`` and ``b`` (member lists sorted by node) hold two tracks of
    one node alive at the same time? A walk over both lists, node by node."""
    x, y = head[a], head[b]
    while x >= 0 and y >= 0:
        if knode[x] < knode[y]:
            x = nxt[x]
        elif knode[y] < knode[x]:
            y = nxt[y]
        else:
            node = knode[x]
            xi = x
            while xi >= 0 and knode[xi] == node:
                if first[xi] == first[xi]:  # lifetime known (not NaN)
                    yi = y
                    while yi >= 0 and knode[yi] == node:
                        if first[yi] == first[yi] and min(last[xi], last[yi]) >= max(
                            first[xi], first[yi]
                        ):
                            return True
                        yi = nxt[yi]
                xi = nxt[xi]
            while x >= 0 and knode[x] == node:
                x = nxt[x]
            while y >= 0 and knode[y] == node:
                y = nxt[y]
    return False


@njit(cache=True)
def _join(a: int, b: int, head: np.ndarray, nxt: np.ndarray, knode: np.ndarray) -> int:
    """Merge the member lists headed ``a`` and ``b`` (both sorted by node, then key index)
    into one sorted list; returns its head."""
    x, y = head[a], head[b]
    start = -1
    tail = -1
    while x >= 0 or y >= 0:
        take_x = y < 0 or (x >= 0 and (knode[x] < knode[y] or (knode[x] == knode[y] and x < y)))
        if take_x:
            k = x
            x = nxt[x]
        else:
            k = y
            y = nxt[y]
        if tail < 0:
            start = k
        else:
            nxt[tail] = k
        tail = k
    nxt[tail] = -1
    return start


@njit(cache=True)
def resolve(
    order: np.ndarray,
    la: np.ndarray,
    lb: np.ndarray,
    gkey: np.ndarray,
    knode: np.ndarray,
    first: np.ndarray,
    last: np.ndarray,
) -> tuple[np.ndarray, int]:
    """The canonical resolution: every link in ``order`` applied in turn, refused when the
    union would hold two co-existing tracks of one node.

    Returns
    -------
    rep : ndarray, shape (n_keys,), int64
        The global id of each key's representative (the smallest global id of its set).
    refused : int
        Links refused by cannot-link.
    """
    n = len(gkey)
    parent = np.arange(n)
    head = np.arange(n)  # per root: first member of its list (sorted by node, key index)
    nxt = np.full(n, -1)
    refused = 0
    for t in range(len(order)):
        i = order[t]
        ra, rb = _root(parent, la[i]), _root(parent, lb[i])
        if ra == rb:
            continue
        if _clash(ra, rb, head, nxt, knode, first, last):
            refused += 1
            continue
        h = _join(ra, rb, head, nxt, knode)
        if gkey[ra] < gkey[rb]:
            parent[rb] = ra
            head[ra] = h
        else:
            parent[ra] = rb
            head[rb] = h
    rep = np.empty(n, np.int64)
    for k in range(n):
        rep[k] = gkey[_root(parent, k)]
    return rep, refused
