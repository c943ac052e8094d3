"""Global identity labels over ``(node, track)`` keys, resolved from the evidence in a
canonical order so that they do not depend on the order of arrival.

*Evidence* is a set of links "key a is the same person as key b", each with a cost (the
association distance of a node's own match; remote evidence, the labels and aliases other
nodes send, has no cost and ranks after every own match), plus the time interval each key
was seen (:meth:`GlobalLabels.note_lifetime`).

Cannot-link: two tracks of the same node that were alive at the same time are two
different people, so a set may not hold both; without this, one wrong match chains whole
crowds into one label.

Resolution: the links of each connected component of the evidence graph are applied in
the order ``(cost, smaller key, larger key)``; a link whose union would put two co-existing
tracks of one node in one set is refused. The representative of a set is its smallest key.
The labels are therefore a function of the evidence set alone (links with their lowest
cost, lifetimes): the same evidence in any order of arrival gives the same labels, also
when unions are refused. A component is resolved again, lazily, whenever a link is added
to it whose union conflicts, or a lifetime change makes two keys of one set co-exist; the
other cases update the sets directly (see :meth:`GlobalLabels.add_link`).
"""

from __future__ import annotations

import math
from bisect import bisect_left, insort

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


def _key(g: int) -> Key:
    """Inverse of ``node * ID_STRIDE + track`` for tracks in [-_HALF, _HALF)."""
    node = (g + _HALF) // ID_STRIDE
    return node, g - node * ID_STRIDE


def _node(g: int) -> int:
    return (g + _HALF) // ID_STRIDE


Span = tuple[float, float]
Entry = tuple[float, int, int]  # (cost, smaller id, larger id): the canonical link order


def _clash(small: dict[int, list[Span]], large: dict[int, list[Span]]) -> bool:
    """Do two sets' lifetimes (node -> intervals) hold co-existing tracks of one node?"""
    for node, spans in small.items():
        other = large.get(node)
        if other:
            for a in spans:
                for b in other:
                    if min(a[1], b[1]) >= max(a[0], b[0]):
                        return True
    return False


def _root(parent: dict[int, int], key: int) -> int:
    """Root of ``key`` in a union-find forest, compressing the path on the way."""
    root = key
    while parent[root] != root:
        root = parent[root]
    while parent[key] != root:
        parent[key], key = root, parent[key]
    return root


def _root_of(parent: dict[int, int], key: int) -> int:
    """:func:`_root` over a forest that holds only the keys linked so far."""
    if key not in parent:
        parent[key] = key
        return key
    return _root(parent, key)


class _Component:
    """A connected component of the evidence graph: its keys, its links in canonical
    order, which of them the last resolution refused, and ``start``: None when the sets
    are resolved, else the first entry from which they must be decided again (the
    decisions before it stand). Since the last resolution: ``fresh``, the links added or
    moved (not decided yet); ``dirty``, keys whose sets must be checked again (a new
    cannot-link inside their set, a link moved away from its decided place)."""

    __slots__ = ("dirty", "entries", "fresh", "keys", "refused", "start")

    def __init__(self, key: int) -> None:
        self.keys: list[int] = [key]
        self.entries: list[Entry] = []  # sorted
        self.refused: set[tuple[int, int]] = set()
        self.start: Entry | None = None  # a single key is resolved: it is its own set
        self.fresh: set[Entry] = set()
        self.dirty: set[int] = set()

    def absorb(self, other: _Component) -> None:
        """Take ``other``'s keys, links, refusals and pending changes (links stay sorted)."""
        self.keys += other.keys
        if len(other.entries) <= 8:
            for entry in other.entries:
                insort(self.entries, entry)
        else:
            self.entries = sorted(self.entries + other.entries)  # two runs: a linear merge
        self.refused |= other.refused
        self.fresh |= other.fresh
        self.dirty |= other.dirty
        self.redo(other.start)

    def redo(self, entry: Entry | None) -> None:
        """Decide the links again from ``entry`` on (None: no change)."""
        if entry is not None and (self.start is None or entry < self.start):
            self.start = entry


class GlobalLabels:
    """Order-independent labels with cannot-link (see the module docstring)."""

    def __init__(self) -> None:
        self._life: dict[int, Span] = {}
        self._cost: dict[tuple[int, int], float] = {}
        self._comp_of: dict[int, int] = {}  # key -> its component's id (union-find)
        self._comps: dict[int, _Component] = {}
        self._rep: dict[int, int] = {}
        self._sets: dict[int, list[int]] = {}
        # one int object per key, shared by all its links (a new int per link would be
        # two 32-byte objects per link; links outnumber keys ~8:1 on campus8)
        self._ints: dict[int, int] = {}

    # --- evidence -------------------------------------------------------------------------

    def note_lifetime(self, key: Key, first: float, last: float) -> None:
        """Record (or extend) the time interval, s, during which track ``key`` was seen."""
        g = key[0] * ID_STRIDE + key[1]
        old = self._life.get(g)
        new = (first, last) if old is None else (min(old[0], first), max(old[1], last))
        if new == old:
            return
        self._life[g] = new
        if g not in self._comp_of:
            return
        comp = self._comps[self._comp(g)]
        # Lifetimes only grow, so cannot-links only appear. One between keys of different
        # current sets changes nothing: the sets at every point of the canonical order are
        # finer than the current ones (also while a later part awaits resolution: the
        # decisions before it are those that built the current sets), so no accepted union
        # joined the two keys, and refused unions stay refused. One inside a set
        # invalidates the decisions from the accepted link that first joined the two keys
        # on (the sets before it kept them apart).
        rep = self._rep.get(g, g)
        members = self._sets.get(rep)
        if members is None:
            return  # alone in its set
        node = key[0]
        clashing = [
            other
            for other in members
            if other != g
            and _node(other) == node
            and _overlap(new, life := self._life.get(other))
            and not _overlap(old, life)
        ]
        if clashing:
            comp.dirty.add(g)
            comp.dirty.update(clashing)
            comp.redo(self._first_joining(comp, g, clashing))

    def _first_joining(self, comp: _Component, g: int, others: list[int]) -> Entry | None:
        """The first accepted link, in canonical order, after which ``g`` shares a set with
        one of ``others`` (the decisions as they stand, before ``comp.start`` if a later
        part awaits resolution); None if no decided link joins them."""
        entries, refused = comp.entries, comp.refused
        stop = bisect_left(entries, comp.start) if comp.start is not None else len(entries)
        parent: dict[int, int] = {}
        for entry in entries[:stop]:
            _, a, b = entry
            if (a, b) in refused:
                continue
            ra, rb = _root_of(parent, a), _root_of(parent, b)
            if ra == rb:
                continue
            if ra < rb:
                parent[rb] = ra
            else:
                parent[ra] = rb
            root = _root_of(parent, g)
            if any(_root_of(parent, o) == root for o in others):
                return entry
        return None

    def union(self, a: Key, b: Key, cost: float = REMOTE) -> Key | None:
        """Add the evidence that ``a`` and ``b`` are one person (``cost``: the match's
        distance; remote evidence ranks last). Returns the representative of both when the
        resolved labels unite them, None when the link is refused."""
        self.add_link(a, b, cost)
        ra, rb = self.find(a), self.find(b)
        return ra if ra == rb else None

    def add_link(self, a: Key, b: Key, cost: float = REMOTE) -> None:
        """Add a link; the labels follow at once, or when next read if the component must
        be resolved again.

        Incremental rules, for a component (or two) resolved before the link:

        - If the union of the current sets of ``a`` and ``b`` has no cannot-link conflict,
          the resolution with the link is the current one with those two sets merged,
          wherever the link falls in the order. By induction over the ordered links: every
          set of the new run lies inside a set of that merged partition, which is
          conflict-free, so a link accepted before is accepted again and the new one is
          too; a link refused before met sets that are, in the new run, supersets of the
          two that conflicted, so it is refused again.
        - Otherwise the component is decided again when next read, from the link's place
          in the order on: the links before it are decided as before (so the sets there
          are the unions of the earlier links that were not refused).
        """
        ga, gb = a[0] * ID_STRIDE + a[1], b[0] * ID_STRIDE + b[1]
        if ga == gb:
            return
        if ga > gb:
            ga, gb = gb, ga
        link = (ga, gb)
        old = self._cost.get(link)
        if old is not None and cost >= old:
            return  # known at this cost or cheaper: nothing changes
        ints = self._ints
        ga, gb = ints.setdefault(ga, ga), ints.setdefault(gb, gb)
        link = (ga, gb)
        self._cost[link] = cost
        ca, cb = self._comp(ga), self._comp(gb)
        comp = self._comps[ca]
        entry = (cost, ga, gb)
        if old is not None:  # a cheaper cost moves the link earlier in the order
            del comp.entries[bisect_left(comp.entries, (old, ga, gb))]
            # fresh again at its new place; its old place is gone, so after it the sets of
            # both ends may differ from the decided ones: checked again (dirty)
            comp.fresh.discard((old, ga, gb))
            comp.dirty.update(link)
        insort(comp.entries, entry)
        if ca != cb:
            lo, hi = (ca, cb) if ca < cb else (cb, ca)
            self._comps[lo].absorb(self._comps.pop(hi))
            self._comp_of[hi] = lo
            comp = self._comps[lo]
        comp.refused.discard(link)
        if comp.start is not None:
            comp.fresh.add(entry)
            comp.redo(entry)
            return
        rep_a, rep_b = self._rep.get(ga, ga), self._rep.get(gb, gb)
        if rep_a == rep_b:
            return  # already one set: the link changes nothing
        set_a, set_b = self._sets.get(rep_a, [ga]), self._sets.get(rep_b, [gb])
        if self._conflict(set_a, set_b):
            comp.fresh.add(entry)
            comp.redo(entry)
        else:
            self._store(sorted(set_a + set_b), drop=(rep_a, rep_b))

    def _comp(self, key: int) -> int:
        """Id of ``key``'s evidence component (created on first use)."""
        parent = self._comp_of
        if key not in parent:
            parent[key] = key
            self._comps[key] = _Component(key)
            return key
        return _root(parent, key)

    # --- resolution -----------------------------------------------------------------------

    def _store(self, members: list[int], drop: tuple[int, ...] = ()) -> None:
        """Record one resolved set (``members`` sorted); ``drop``: representatives it ends."""
        for k in drop:
            self._sets.pop(k, None)
        rep = members[0]
        self._sets[rep] = members
        for k in members:
            self._rep[k] = rep

    def _resolve(self, comp: _Component) -> None:
        """Decide the component's links in canonical order from ``comp.start`` on, refusing
        cannot-link unions; the links before it are replayed as decided, without checks.

        After ``start`` a set is *touched* once it may differ from the set the last
        decisions built at the same point of the order: it holds a dirty key, or came from
        a link decided differently or a fresh link. The link between two untouched sets
        keeps its last decision, since the sets are the same and no cannot-link appeared
        inside them (that would have made a key dirty). Every other link is checked. So
        the result is the full resolution's, and the checks are confined to what changed.
        A set's lifetimes (node -> spans) are gathered when a check first needs them, and
        only touched sets that differ from the stored ones are stored again.
        """
        entries, refused, fresh = comp.entries, comp.refused, comp.fresh
        start = bisect_left(entries, comp.start) if comp.start is not None else len(entries)
        parent = {k: k for k in comp.keys}
        for _, a, b in entries[:start]:
            if (a, b) not in refused:
                ra = a if parent[a] == a else _root(parent, a)
                rb = b if parent[b] == b else _root(parent, b)
                if ra != rb:
                    if ra < rb:
                        parent[rb] = ra
                    else:
                        parent[ra] = rb
        sets: dict[int, list[int]] = {}
        for k in comp.keys:
            sets.setdefault(k if parent[k] == k else _root(parent, k), []).append(k)
        touched = {_root(parent, k) for k in comp.dirty if k in parent}
        # per set: node -> the lifetimes of its keys there, so that a conflict check costs
        # the smaller set's size (merged small into large)
        lives: dict[int, dict[int, list[Span]]] = {}
        for entry in entries[start:]:
            _, a, b = entry
            ra = a if parent[a] == a else _root(parent, a)
            rb = b if parent[b] == b else _root(parent, b)
            if ra == rb:
                refused.discard((a, b))
                continue
            new = entry in fresh if fresh else False
            if not new and ra not in touched and rb not in touched:
                if (a, b) not in refused:  # accepted as before: the same union
                    lives.pop(ra, None)
                    lives.pop(rb, None)
                    self._join(parent, sets, ra, rb)
                continue
            la, lb = lives.get(ra), lives.get(rb)
            if la is None:
                la = lives[ra] = self._lives(sets[ra])
            if lb is None:
                lb = lives[rb] = self._lives(sets[rb])
            if len(la) > len(lb):
                la, lb = lb, la
            if _clash(la, lb):
                if not new and (a, b) not in refused:  # accepted last time: both differ now
                    touched.add(ra)
                    touched.add(rb)
                refused.add((a, b))
                continue
            refused.discard((a, b))
            lo, hi = self._join(parent, sets, ra, rb)
            for node, spans in la.items():
                lb.setdefault(node, []).extend(spans)
            lives[lo] = lb
            lives.pop(hi, None)
            touched.add(lo)
        # an untouched set is the set the last decisions built, which is stored
        stored = self._sets
        for root in touched:
            members = sets.get(root)
            if members is None:
                continue  # absorbed by another touched set
            members.sort()
            if stored.get(members[0]) == members:
                continue  # the same set as stored: its keys' representative is unchanged
            self._store(members)
            for k in members[1:]:
                stored.pop(k, None)
        comp.start = None
        fresh.clear()
        comp.dirty.clear()

    @staticmethod
    def _join(
        parent: dict[int, int], sets: dict[int, list[int]], ra: int, rb: int
    ) -> tuple[int, int]:
        """Unite the sets rooted at ``ra`` and ``rb`` (the smaller root stays); returns
        ``(kept root, absorbed root)``."""
        lo, hi = (ra, rb) if ra < rb else (rb, ra)
        parent[hi] = lo
        big, small = sets[lo], sets.pop(hi)
        if len(big) < len(small):
            big, small = small, big
        big += small
        sets[lo] = big
        return lo, hi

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
        return _clash(la, lb) if len(la) <= len(lb) else _clash(lb, la)

    def conflict(self, a: Key, b: Key) -> bool:
        """Would uniting the current sets of ``a`` and ``b`` join two co-existing tracks
        of one node?"""
        return self._conflict(self._members(a), self._members(b))

    # --- queries --------------------------------------------------------------------------

    def _find(self, g: int) -> int:
        if g not in self._comp_of:
            return g
        comp = self._comps[self._comp(g)]
        if comp.start is not None:
            self._resolve(comp)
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

    def global_id(self, node: int, track: int) -> int:
        """The integer global id of a node's local track."""
        return self._find(node * ID_STRIDE + track)

    @property
    def refused(self) -> int:
        """Links refused by cannot-link in the current resolution."""
        total = 0
        for comp in self._comps.values():
            if comp.start is not None:
                self._resolve(comp)
            total += len(comp.refused)
        return total

    def snapshot(self) -> dict[Key, Key]:
        """Representative of every key with evidence (for comparisons in tests)."""
        return {_key(g): _key(self._find(g)) for g in self._comp_of}
