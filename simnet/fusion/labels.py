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
to it or a lifetime change makes two of its same-node keys co-exist.
"""

from __future__ import annotations

import math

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


class _Component:
    """A connected component of the evidence graph: its keys (by node) and links."""

    __slots__ = ("by_node", "dirty", "keys", "links", "refused")

    def __init__(self, key: Key) -> None:
        self.keys: list[Key] = [key]
        self.by_node: dict[int, list[Key]] = {key[0]: [key]}
        self.links: list[Link] = []
        self.dirty = False  # a single key is resolved: it is its own set
        self.refused = 0

    def absorb(self, other: _Component) -> None:
        self.keys += other.keys
        for node, keys in other.by_node.items():
            self.by_node.setdefault(node, []).extend(keys)
        self.links += other.links
        self.dirty = True


class GlobalLabels:
    """Order-independent labels with cannot-link (see the module docstring)."""

    def __init__(self) -> None:
        self._life: dict[Key, tuple[float, float]] = {}
        self._cost: dict[Link, float] = {}
        self._comp_of: dict[Key, Key] = {}  # key -> its component's id (union-find)
        self._comps: dict[Key, _Component] = {}
        self._rep: dict[Key, Key] = {}
        self._sets: dict[Key, list[Key]] = {}

    # --- evidence -------------------------------------------------------------------------

    def note_lifetime(self, key: Key, first: float, last: float) -> None:
        """Record (or extend) the time interval, s, during which track ``key`` was seen."""
        old = self._life.get(key)
        new = (first, last) if old is None else (min(old[0], first), max(old[1], last))
        if new == old:
            return
        self._life[key] = new
        if key not in self._comp_of:
            return
        comp = self._comps[self._comp(key)]
        if comp.dirty:
            return
        for other in comp.by_node.get(key[0], ()):
            if other != key and _overlap(new, self._life.get(other)) != _overlap(
                old, self._life.get(other)
            ):
                comp.dirty = True  # a cannot-link appeared: decide the component again
                return

    def union(self, a: Key, b: Key, cost: float = REMOTE) -> Key | None:
        """Add the evidence that ``a`` and ``b`` are one person (``cost``: the match's
        distance; remote evidence ranks last). Returns the representative of both when the
        resolved labels unite them, None when the link is refused."""
        self.add_link(a, b, cost)
        ra, rb = self.find(a), self.find(b)
        return ra if ra == rb else None

    def add_link(self, a: Key, b: Key, cost: float = REMOTE) -> None:
        """:meth:`union` without resolving now (labels are resolved when next read).

        A component whose links were all accepted is one set; a link that unites two such
        components without a cannot-link conflict leaves every link accepted, so the sets
        are merged directly instead of resolving the component again (the same result).
        """
        if a == b:
            return
        link = (a, b) if a < b else (b, a)
        old = self._cost.get(link)
        if old is not None and cost >= old:
            return  # known at this cost or cheaper: nothing changes
        self._cost[link] = cost
        ca, cb = self._comp(a), self._comp(b)
        comp_a, comp_b = self._comps[ca], self._comps[cb]
        if old is None:
            comp_a.links.append(link)
        if ca == cb:
            # all accepted before (one set): a cheaper or repeated link changes nothing
            comp_a.dirty = comp_a.dirty or comp_a.refused > 0
            return
        clean = not (comp_a.dirty or comp_b.dirty or comp_a.refused or comp_b.refused)
        set_a = self._sets.get(self._rep.get(a, a), [a]) if clean else []
        set_b = self._sets.get(self._rep.get(b, b), [b]) if clean else []
        lo, hi = (ca, cb) if ca < cb else (cb, ca)
        self._comps[lo].absorb(self._comps.pop(hi))
        self._comp_of[hi] = lo
        merged = self._comps[lo]
        if not clean or self._conflict(set_a, set_b):
            return  # absorb() marked it dirty: resolve from the links when read
        members = sorted(set_a + set_b)
        rep = members[0]
        for k in (set_a[0], set_b[0]):
            self._sets.pop(k, None)
        self._sets[rep] = members
        for k in members:
            self._rep[k] = rep
        merged.dirty = False

    def _comp(self, key: Key) -> Key:
        """Id of ``key``'s evidence component (created on first use)."""
        parent = self._comp_of
        if key not in parent:
            parent[key] = key
            self._comps[key] = _Component(key)
            return key
        root = key
        while parent[root] != root:
            root = parent[root]
        while parent[key] != root:
            parent[key], key = root, parent[key]
        return root

    # --- resolution -----------------------------------------------------------------------

    def _resolve(self, comp: _Component) -> None:
        """Apply the component's links in canonical order, refusing cannot-link unions."""
        parent = {k: k for k in comp.keys}
        sets = {k: [k] for k in comp.keys}

        def root(k: Key) -> Key:
            while parent[k] != k:
                k = parent[k]
            return k

        cost = self._cost
        comp.links.sort(key=lambda link: (cost[link], link))
        comp.refused = 0
        for a, b in comp.links:
            ra, rb = root(a), root(b)
            if ra == rb:
                continue
            if self._conflict(sets[ra], sets[rb]):
                comp.refused += 1
                continue
            lo, hi = (ra, rb) if ra < rb else (rb, ra)
            parent[hi] = lo
            sets[lo] += sets.pop(hi)
        for rep, members in sets.items():
            members.sort()
            self._sets[rep] = members
            for k in members:
                self._rep[k] = rep
                if k != rep:
                    self._sets.pop(k, None)
        comp.dirty = False

    def _conflict(self, set_a: list[Key], set_b: list[Key]) -> bool:
        """Would uniting the two sets join two co-existing tracks of one node?"""
        life = self._life
        for ka in set_a:
            la = life.get(ka)
            if la is None:
                continue
            for kb in set_b:
                if kb[0] == ka[0] and _overlap(la, life.get(kb)):
                    return True
        return False

    def conflict(self, a: Key, b: Key) -> bool:
        """Would uniting the current sets of ``a`` and ``b`` join two co-existing tracks
        of one node?"""
        return self._conflict(self.members(a), self.members(b))

    # --- queries --------------------------------------------------------------------------

    def find(self, key: Key) -> Key:
        """Representative of ``key`` (itself if never linked)."""
        if key not in self._comp_of:
            return key
        comp = self._comps[self._comp(key)]
        if comp.dirty:
            self._resolve(comp)
        return self._rep.get(key, key)

    def members(self, key: Key) -> list[Key]:
        """Every key in the set of ``key``, sorted."""
        rep = self.find(key)
        return list(self._sets.get(rep, [key]))

    def global_id(self, node: int, track: int) -> int:
        """The integer global id of a node's local track."""
        return key_to_global(self.find((node, track)))

    @property
    def refused(self) -> int:
        """Links refused by cannot-link in the current resolution."""
        total = 0
        for comp in self._comps.values():
            if comp.dirty:
                self._resolve(comp)
            total += comp.refused
        return total

    def snapshot(self) -> dict[Key, Key]:
        """Representative of every key with evidence (for comparisons in tests)."""
        return {k: self.find(k) for k in self._comp_of}
