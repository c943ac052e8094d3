"""Global identity labels: a union-find over ``(node, track)`` keys (DESIGN.md §5).

The representative of a united set is its smallest key, so every node that has
seen the same evidence agrees on the label, in any order of arrival.
"""

from __future__ import annotations

ID_STRIDE = 1_000_000  # global_id = node_index * ID_STRIDE + local track id

Key = tuple[int, int]


def key_to_global(key: Key) -> int:
    """``(node_index, track_id)`` → the integer global id written in the tables."""
    return key[0] * ID_STRIDE + key[1]


def global_to_key(global_id: int) -> Key:
    """Inverse of :func:`key_to_global`."""
    return divmod(int(global_id), ID_STRIDE)  # type: ignore[return-value]


class GlobalLabels:
    """Union-find with the smallest key as representative."""

    def __init__(self) -> None:
        self._parent: dict[Key, Key] = {}

    def find(self, key: Key) -> Key:
        """Representative of ``key`` (itself if never united)."""
        parent = self._parent
        root = key
        while root in parent and parent[root] != root:
            root = parent[root]
        while key in parent and parent[key] != root:  # path compression
            parent[key], key = root, parent[key]
        return root

    def union(self, a: Key, b: Key) -> Key:
        """Unite the sets of ``a`` and ``b``; returns the new representative."""
        ra, rb = self.find(a), self.find(b)
        if ra == rb:
            return ra
        lo, hi = (ra, rb) if ra < rb else (rb, ra)
        self._parent[hi] = lo
        self._parent.setdefault(lo, lo)
        return lo

    def global_id(self, node: int, track: int) -> int:
        """The integer global id of a node's local track."""
        return key_to_global(self.find((node, track)))

    def clear_node(self, node: int) -> None:
        """Forget the local keys of ``node`` (a node restarting with empty state keeps nothing)."""
        self._parent = {k: v for k, v in self._parent.items() if k[0] != node and v[0] != node}
