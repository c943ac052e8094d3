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


class _Grow:
    """A growable 1-D array (amortised appends)."""

    __slots__ = ("data", "n")

    def __init__(self, dtype: type, fill: float = 0) -> None:
        self.data = np.full(64, fill, dtype)
        self.n = 0

    def append(self, value: float) -> int:
        if self.n == len(self.data):
            more = np.full(len(self.data), self.data[0], self.data.dtype)
            self.data = np.concatenate([self.data, more])
        self.data[self.n] = value
        self.n += 1
        return self.n - 1

    @property
    def view(self) -> np.ndarray:
        return self.data[: self.n]


class GlobalLabels:
    """Order-independent labels with cannot-link (see the module docstring)."""

    def __init__(self) -> None:
        self._life: dict[int, Span] = {}
        # (smaller id, larger id), packed into one int (a tuple would take ~64 more bytes per
        # link: millions in an hour-long run) -> link index
        self._link: dict[int, int] = {}
        # per link: cost, the two keys' global ids and local indices
        self._cost = _Grow(np.float64)
        self._ga, self._gb = _Grow(np.int64), _Grow(np.int64)
        self._la, self._lb = _Grow(np.int64), _Grow(np.int64)
        # per key (local index): global id, node, lifetime (NaN: unknown)
        self._local: dict[int, int] = {}
        self._gkey, self._knode = _Grow(np.int64), _Grow(np.int64)
        self._first, self._last = _Grow(np.float64, np.nan), _Grow(np.float64, np.nan)
        self._reps = _Grow(np.int64)  # per key: its representative's global id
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
        self._first.data[k], self._last.data[k] = new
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
            self._link[link] = i = self._cost.append(cost)
            self._ga.append(ga)
            self._gb.append(gb)
            self._la.append(self._key_index(ga))
            self._lb.append(self._key_index(gb))
            self._new.append(i)
        elif cost < self._cost.data[i]:
            self._cost.data[i] = cost  # a cheaper cost moves the link earlier in the order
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
            self._local[g] = k = self._gkey.append(g)
            self._knode.append(_node(g))
            life = self._life.get(g, (np.nan, np.nan))
            self._first.append(life[0])
            self._last.append(life[1])
            self._reps.append(g)
        return k

    # --- resolution -----------------------------------------------------------------------

    def _store(self, members: list[int], drop: tuple[int, ...] = ()) -> None:
        """Record one resolved set (``members`` sorted); ``drop``: representatives it ends."""
        for k in drop:
            self._sets.pop(k, None)
        rep = members[0]
        self._sets[rep] = members
        local, reps = self._local, self._reps.data
        for k in members:
            self._rep[k] = rep
            reps[local[k]] = rep

    def _sorted_links(self) -> np.ndarray:
        """Every link in canonical order (the last order with the new and moved links merged
        in)."""
        from simnet.fusion.labels_kernel import merge_order

        if not self._new and not self._moved:
            return self._order
        cost, ga, gb = self._cost.view, self._ga.view, self._gb.view
        order = self._order
        if self._moved:
            moved = np.unique(np.array(self._moved, np.int64))
            order = order[~np.isin(order, moved)]
            fresh = np.union1d(moved, np.array(self._new, np.int64))
        else:
            fresh = np.array(self._new, np.int64)
        fresh = fresh[np.lexsort((gb[fresh], ga[fresh], cost[fresh]))]
        self._order = merge_order(order, fresh, cost, ga, gb)
        self._new, self._moved = [], []
        return self._order

    def _resolve(self) -> None:
        """Resolve every link again from the definition, then store the sets that changed."""
        from simnet.fusion.labels_kernel import resolve

        order = self._sorted_links()
        gkey = self._gkey.view
        rep, self._refused = resolve(
            order,
            self._la.view,
            self._lb.view,
            gkey,
            self._knode.view,
            self._first.view,
            self._last.view,
        )
        old = self._reps.view.copy()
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
                    self._reps.data[self._local[members[0]]] = members[0]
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
