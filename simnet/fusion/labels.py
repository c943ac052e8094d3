"""Global identity labels: a union-find over ``(node, track)`` keys.

The representative of a united set is its smallest key, so every node that has seen
the same evidence agrees on the label, in any order of arrival.

Cannot-link: two tracks of the same node that were alive at the same time are two
different people, so a union that would put them in one set is refused (when the
lifetimes of the keys are known, :meth:`GlobalLabels.note_lifetime`). Without it, one
wrong match chains whole crowds into one label. Evidence free of such conflicts gives
the same labels in any order.
"""

from __future__ import annotations

ID_STRIDE = 1_000_000  # global_id = node_index * ID_STRIDE + local track id

Key = tuple[int, int]


def key_to_global(key: Key) -> int:
    """``(node_index, track_id)`` → the integer global id written in the tables."""
    return key[0] * ID_STRIDE + key[1]


def global_to_key(global_id: int) -> Key:
    """Inverse of :func:`key_to_global`."""
    node, track = divmod(int(global_id), ID_STRIDE)
    return node, track


class GlobalLabels:
    """Union-find with the smallest key as representative, and the members of each set."""

    def __init__(self) -> None:
        self._parent: dict[Key, Key] = {}
        self._members: dict[Key, list[Key]] = {}
        self._life: dict[Key, tuple[float, float]] = {}
        self.refused = 0

    def note_lifetime(self, key: Key, first: float, last: float) -> None:
        """Record (or extend) the time interval, s, during which track ``key`` was seen."""
        old = self._life.get(key)
        self._life[key] = (first, last) if old is None else (min(old[0], first), max(old[1], last))

    def conflict(self, a: Key, b: Key) -> bool:
        """Would uniting ``a`` and ``b`` join two co-existing tracks of one node?"""
        life = self._life
        set_a = self._members.get(self.find(a), [self.find(a)])
        set_b = self._members.get(self.find(b), [self.find(b)])
        for ka in set_a:
            la = life.get(ka)
            if la is None:
                continue
            for kb in set_b:
                if kb[0] != ka[0]:
                    continue
                lb = life.get(kb)
                if lb is not None and min(la[1], lb[1]) >= max(la[0], lb[0]):
                    return True
        return False

    def find(self, key: Key) -> Key:
        """Representative of ``key`` (itself if never united)."""
        parent = self._parent
        root = key
        while root in parent and parent[root] != root:
            root = parent[root]
        while key in parent and parent[key] != root:  # path compression
            parent[key], key = root, parent[key]
        return root

    def union(self, a: Key, b: Key) -> Key | None:
        """Unite the sets of ``a`` and ``b``; returns the new representative.

        Returns None (and changes nothing) if the union would join two co-existing tracks
        of one node.
        """
        ra, rb = self.find(a), self.find(b)
        if ra == rb:
            return ra
        if self.conflict(ra, rb):
            self.refused += 1
            return None
        lo, hi = (ra, rb) if ra < rb else (rb, ra)
        self._parent[hi] = lo
        self._parent.setdefault(lo, lo)
        members = self._members.pop(hi, [hi])
        self._members.setdefault(lo, [lo]).extend(members)
        return lo

    def members(self, key: Key) -> list[Key]:
        """Every key in the set of ``key``, sorted."""
        return sorted(self._members.get(self.find(key), [key]))

    def global_id(self, node: int, track: int) -> int:
        """The integer global id of a node's local track."""
        return key_to_global(self.find((node, track)))

    def snapshot(self) -> dict[Key, Key]:
        """Representative of every key this structure has seen (for comparisons in tests)."""
        return {k: self.find(k) for k in self._parent}
