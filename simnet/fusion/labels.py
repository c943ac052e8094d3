"""Global identity labels over ``(node, track)`` keys, resolved from the evidence in a
canonical order so that they do not depend on the order of arrival.

*Evidence* is a set of links "key a is the same person as key b", each with a cost (the
association distance of a node's own match; remote evidence, the labels and aliases other
nodes send, has no cost and ranks after every own match), plus the time interval each key
was seen (:meth:`GlobalLabels.note_lifetime`).

Cannot-link: two tracks of the same node that were alive at the same time are two
different people, so a set may not hold both; without this, one wrong match chains whole
crowds into one label.

Resolution: the links are applied in the order ``(cost, smaller key, larger key)``; a link
whose union would put two co-existing tracks of one node in one set is refused. The
representative of a set is its smallest key. The labels are therefore a function of the
evidence set alone (links with their lowest cost, lifetimes): the same evidence in any
order of arrival gives the same labels, also when unions are refused.

Most new evidence needs no resolution: a link whose two current sets may be united without
a conflict unites them (whatever its place in the order, see :meth:`GlobalLabels.add_link`),
and a lifetime that makes no two keys of one set co-exist changes nothing. Otherwise the
labels are resolved again, from the definition, when next read: a compiled pass over every
link in order (:mod:`simnet.fusion.labels_kernel`).
"""

from __future__ import annotations

import math
from bisect import bisect_left

import numpy as np

from analysis.clear_stream import grow

ID_STRIDE = 1_000_000  # global_id = node_index * ID_STRIDE + local track id

Key = tuple[int, int]
Link = tuple[Key, Key]
REMOTE = math.inf  # the cost of evidence received from other nodes


def key_to_global(key: Key) -> int:
    """``(node_index, track_id)`` → the integer global id written in the tables."""
    return key[0] * ID_STRIDE + key[1]


def global_to_key(global_id: int) -> Key:
    """Inverse of :func:`key_to_global`."""
    node, track = divmod(int(global_id), ID_STRIDE)
    return node, track


def _overlap(a: tuple[float, float] | None, b: tuple[float, float] | None) -> bool:
    return a is not None and b is not None and min(a[1], b[1]) >= max(a[0], b[0])


# Inside, a key is its global id (node * ID_STRIDE + track): ordered as the key tuples are
# (for tracks in [-ID_STRIDE/2, ID_STRIDE/2), -1 included), and cheaper to hash and compare
# than tuples on the hot paths.
_HALF = ID_STRIDE // 2
_PACK = 1 << 40  # a link's two ids as one int: ids of up to ~550,000 nodes


def _key(g: int) -> Key:
    """Inverse of ``node * ID_STRIDE + track`` for tracks in [-_HALF, _HALF)."""
    node = (g + _HALF) // ID_STRIDE
    return node, g - node * ID_STRIDE


def _node(g: int) -> int:
    return (g + _HALF) // ID_STRIDE


Span = tuple[float, float]


class GlobalLabels:
    """Order-independent labels with cannot-link (see the module docstring)."""

    def __init__(self) -> None:
        self._life: dict[int, Span] = {}
        # (smaller id, larger id), packed into one int (a tuple would take ~64 more bytes per
        # link: millions in an hour-long run) -> link index
        self._link: dict[int, int] = {}
        # per link (index = order added, len(self._link) of them; arrays grow by
        # doubling): cost, local indices of the smaller and the larger key
        self._cost = np.zeros(0)
        self._la, self._lb = np.zeros(0, np.int64), np.zeros(0, np.int64)
        # per key (local index, len(self._local) of them): global id, node, lifetime
        # (NaN: unknown), representative's global id
        self._local: dict[int, int] = {}
        self._gkey, self._knode = np.zeros(0, np.int64), np.zeros(0, np.int64)
        self._first, self._last = np.zeros(0), np.zeros(0)
        self._reps = np.zeros(0, np.int64)
        self._order = np.zeros(0, np.int64)  # links in canonical order, as of the last sort
        self._new: list[int] = []  # links added since
        self._moved: list[int] = []  # links of the order whose cost fell since
        self._rep: dict[int, int] = {}  # key -> representative, for keys in sets of >= 2
        self._sets: dict[int, list[int]] = {}  # representative -> sorted keys (>= 2)
        self._stale = False  # the sets must be resolved again before the next read
        self._refused = 0

    # --- evidence -------------------------------------------------------------------------

    def note_lifetime(self, key: Key, first: float, last: float) -> None:
        """Record (or extend) the time interval, s, during which track ``key`` was seen."""
        g = key[0] * ID_STRIDE + key[1]
        old = self._life.get(g)
        new = (first, last) if old is None else (min(old[0], first), max(old[1], last))
        if new == old:
            return
        self._life[g] = new
        k = self._local.get(g)
        if k is None:
            return
        self._first[k], self._last[k] = new
        if self._stale:
            return
        # Lifetimes only grow, so cannot-links only appear. One between keys of different
        # current sets changes nothing: the resolution's sets at every point of the order
        # are finer than the current ones, so no accepted union joined the two keys, and
        # refused unions stay refused. One inside a set needs a new resolution.
        members = self._sets.get(self._rep.get(g, g))
        if members is None:
            return  # alone in its set
        base = key[0] * ID_STRIDE  # the node's keys are one slice of the sorted members
        lo, hi = bisect_left(members, base - _HALF), bisect_left(members, base + _HALF)
        for other in members[lo:hi]:
            if (
                other != g
                and _overlap(new, life := self._life.get(other))
                and not _overlap(old, life)
            ):
                self._stale = True
                return

    def union(self, a: Key, b: Key, cost: float = REMOTE) -> Key | None:
        """Add the evidence that ``a`` and ``b`` are one person (``cost``: the match's
        distance; remote evidence ranks last). Returns the representative of both when the
        resolved labels unite them, None when the link is refused."""
        self.add_link(a, b, cost)
        ra, rb = self.find(a), self.find(b)
        return ra if ra == rb else None

    def add_link(self, a: Key, b: Key, cost: float = REMOTE) -> None:
        """Add a link; the labels follow at once, or when next read if they must be
        resolved again.

        Incremental rule, when the labels are resolved: if the union of the current sets
        of ``a`` and ``b`` has no cannot-link conflict, the resolution with the link is the
        current one with those two sets merged, wherever the link falls in the order (also
        for a known link at a lower cost, which moves it earlier). By induction over the
        ordered links: every set of the new run lies inside a set of that merged partition,
        which is conflict-free, so a link accepted before is accepted again and the new one
        is too; a link refused before met sets that are, in the new run, supersets of the
        two that conflicted, so it is refused again. Otherwise the labels are resolved
        again when next read.
        """
        ga, gb = a[0] * ID_STRIDE + a[1], b[0] * ID_STRIDE + b[1]
        if ga == gb:
            return
        if ga > gb:
            ga, gb = gb, ga
        link = ga * _PACK + gb  # unique for |ids| < _PACK / 2
        i = self._link.get(link)
        if i is None:
            self._link[link] = i = len(self._link)
            ka, kb = self._key_index(ga), self._key_index(gb)
            if i == len(self._cost):
                self._cost = grow(self._cost, i + 1)
                self._la, self._lb = grow(self._la, i + 1), grow(self._lb, i + 1)
            self._cost[i], self._la[i], self._lb[i] = cost, ka, kb
            self._new.append(i)
        elif cost < self._cost[i]:
            self._cost[i] = cost  # a cheaper cost moves the link earlier in the order
            if i < len(self._order):  # sorted in before (links are numbered in order added)
                self._moved.append(i)
        else:
            return  # known at this cost or cheaper: nothing changes
        if self._stale:
            return
        rep_a, rep_b = self._rep.get(ga, ga), self._rep.get(gb, gb)
        if rep_a == rep_b:
            return  # already one set: the link changes nothing
        set_a, set_b = self._sets.get(rep_a, [ga]), self._sets.get(rep_b, [gb])
        if self._conflict(set_a, set_b):
            self._stale = True
        else:
            self._store(sorted(set_a + set_b), drop=(rep_a, rep_b))

    def _key_index(self, g: int) -> int:
        """Local index of key ``g`` (created on first use, with its lifetime if known)."""
        k = self._local.get(g)
        if k is None:
            self._local[g] = k = len(self._local)
            if k == len(self._gkey):
                self._gkey, self._knode = grow(self._gkey, k + 1), grow(self._knode, k + 1)
                self._first, self._last = grow(self._first, k + 1), grow(self._last, k + 1)
                self._reps = grow(self._reps, k + 1)
            self._gkey[k], self._knode[k], self._reps[k] = g, _node(g), g
            self._first[k], self._last[k] = self._life.get(g, (np.nan, np.nan))
        return k

    # --- resolution -----------------------------------------------------------------------

    def _store(self, members: list[int], drop: tuple[int, ...] = ()) -> None:
        """Record one resolved set (``members`` sorted); ``drop``: representatives it ends."""
        for k in drop:
            self._sets.pop(k, None)
        rep = members[0]
        self._sets[rep] = members
        local, reps = self._local, self._reps
        for k in members:
            self._rep[k] = rep
            reps[local[k]] = rep

    def _sorted_links(self) -> np.ndarray:
        """Every link in canonical order (the last order with the new and moved links merged
        in)."""
        from simnet.fusion.labels_kernel import merge_order

        if not self._new and not self._moved:
            return self._order
        n, m = len(self._link), len(self._local)
        cost, la, lb, gkey = self._cost[:n], self._la[:n], self._lb[:n], self._gkey[:m]
        order = self._order
        if self._moved:
            moved = np.unique(np.array(self._moved, np.int64))
            order = order[~np.isin(order, moved)]
            fresh = np.union1d(moved, np.array(self._new, np.int64))
        else:
            fresh = np.array(self._new, np.int64)
        fresh = fresh[np.lexsort((gkey[lb[fresh]], gkey[la[fresh]], cost[fresh]))]
        self._order = merge_order(order, fresh, cost, la, lb, gkey)
        self._new, self._moved = [], []
        return self._order

    def _resolve(self) -> None:
        """Resolve every link again from the definition, then store the sets that changed."""
        from simnet.fusion.labels_kernel import resolve

        order = self._sorted_links()
        n, m = len(self._link), len(self._local)
        gkey = self._gkey[:m]
        rep, self._refused = resolve(
            order,
            self._la[:n],
            self._lb[:n],
            gkey,
            self._knode[:m],
            self._first[:m],
            self._last[:m],
        )
        old = self._reps[:m].copy()
        changed = np.flatnonzero(rep != old)
        self._stale = False
        if len(changed) == 0:
            return
        touched = np.union1d(rep[changed], old[changed])
        hit = np.isin(rep, touched) | np.isin(old, touched)
        keys, reps = gkey[hit], rep[hit]
        for r in np.unique(old[hit]).tolist():
            self._sets.pop(r, None)
        by = np.lexsort((keys, reps))
        keys, reps = keys[by].tolist(), reps[by].tolist()
        start = 0
        for end in range(1, len(keys) + 1):
            if end == len(keys) or reps[end] != reps[start]:
                members = keys[start:end]
                if len(members) > 1:
                    self._store(members)
                else:
                    self._rep.pop(members[0], None)
                    self._reps[self._local[members[0]]] = members[0]
                start = end

    def _lives(self, keys: list[int]) -> dict[int, list[Span]]:
        """Node -> the lifetimes of ``keys`` seen on it (keys without one left out)."""
        by_node: dict[int, list[Span]] = {}
        for k in keys:
            span = self._life.get(k)
            if span is not None:
                by_node.setdefault(_node(k), []).append(span)
        return by_node

    def _conflict(self, set_a: list[int], set_b: list[int]) -> bool:
        """Would uniting the two sets join two co-existing tracks of one node?"""
        la, lb = self._lives(set_a), self._lives(set_b)
        if len(la) > len(lb):
            la, lb = lb, la
        for node, spans in la.items():
            other = lb.get(node)
            if other:
                for x in spans:
                    for y in other:
                        if min(x[1], y[1]) >= max(x[0], y[0]):
                            return True
        return False

    def conflict(self, a: Key, b: Key) -> bool:
        """Would uniting the current sets of ``a`` and ``b`` join two co-existing tracks
        of one node?"""
        return self._conflict(self._members(a), self._members(b))

    # --- queries --------------------------------------------------------------------------

    def _find(self, g: int) -> int:
        if self._stale:
            self._resolve()
        return self._rep.get(g, g)

    def _members(self, key: Key) -> list[int]:
        g = key[0] * ID_STRIDE + key[1]
        return self._sets.get(self._find(g), [g])

    def find(self, key: Key) -> Key:
        """Representative of ``key`` (itself if never linked)."""
        return _key(self._find(key[0] * ID_STRIDE + key[1]))

    def members(self, key: Key) -> list[Key]:
        """Every key in the set of ``key``, sorted."""
        return [_key(g) for g in self._members(key)]

    def member_ids(self, node: int, track: int) -> list[int]:
        """The global ids (:func:`key_to_global`) of every key in the set of ``(node,
        track)``, sorted; the list is the labels' own: do not modify it."""
        return self._members((node, track))

    def global_id(self, node: int, track: int) -> int:
        """The integer global id of a node's local track."""
        return self._find(node * ID_STRIDE + track)

    @property
    def refused(self) -> int:
        """Links refused by cannot-link in the current resolution."""
        if self._stale:
            self._resolve()
        return self._refused

    def snapshot(self) -> dict[Key, Key]:
        """Representative of every key with evidence (for comparisons in tests)."""
        return {_key(g): _key(self._find(g)) for g in self._local}
