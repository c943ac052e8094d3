"""Galleries received from other nodes, cached per (sender, track) with their age.

A camera must be able to match a person it sees now with a track another camera ended
minutes ago (non-overlapping views), so received galleries are kept until they are
``ttl`` seconds older than the newest information, not replaced batch by batch.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from simnet.fusion.messages import FeatureBlock


@dataclass
class RemoteView:
    """The cached galleries of one sender, as arrays.

    Attributes
    ----------
    local_ids : ndarray, shape (k,), int64
    first_seen, last_seen : ndarray, shape (k,), float64
        Track lifetimes at the sender, s.
    bins : ndarray, shape (k, L, D), float32
    counts : ndarray, shape (k, L), int64
    """

    local_ids: np.ndarray
    first_seen: np.ndarray
    last_seen: np.ndarray
    bins: np.ndarray
    counts: np.ndarray

    def __len__(self) -> int:
        return len(self.local_ids)

    def subset(self, keep: np.ndarray) -> RemoteView:
        """The entries selected by a boolean mask."""
        return RemoteView(
            self.local_ids[keep],
            self.first_seen[keep],
            self.last_seen[keep],
            self.bins[keep],
            self.counts[keep],
        )


class GalleryCache:
    """Latest gallery of every track of one sender, expired after ``ttl`` seconds.

    Feature vectors may arrive still encoded (a :class:`~simnet.fusion.messages.FeatureBlock`):
    they are decoded only when :meth:`view` needs them, and only for the tracks whose latest
    gallery is in that message (a message all of whose tracks were updated again before
    being viewed is never decoded).
    """

    def __init__(self, ttl: float) -> None:
        self.ttl = ttl
        self.batch = -1
        self._rows: dict[int, int] = {}
        self._view: RemoteView | None = None
        # cache row -> (pending block id, row in that message); blocks with their row count
        self._pending: dict[int, tuple[int, int]] = {}
        self._blocks: dict[int, list[Any]] = {}  # id -> [block, rows still pointing at it]
        self._next_block = 0

    def update(
        self,
        batch: int,
        local_ids: np.ndarray,
        first_seen: np.ndarray,
        last_seen: np.ndarray,
        bins: np.ndarray | FeatureBlock,
        counts: np.ndarray,
    ) -> bool:
        """Store a batch (ignored if not newer than the last one); returns whether it was used.

        ``bins`` is ``(k, L, D)`` float32, or the message's encoded :class:`FeatureBlock`.
        """
        if batch <= self.batch:
            return False
        self.batch = batch
        shape = (bins.n_slots, bins.dim) if isinstance(bins, FeatureBlock) else bins.shape[1:]
        v = self._view
        if v is None or v.bins.shape[1:] != shape:
            self._rows = {}
            self._pending, self._blocks = {}, {}
            v = self._view = RemoteView(
                np.zeros(0, np.int64),
                np.zeros(0),
                np.zeros(0),
                np.zeros((0, *shape), np.float32),
                np.zeros((0, shape[0]), np.int64),
            )
        new = [i for i, tid in enumerate(local_ids.tolist()) if tid not in self._rows]
        if new:
            base = len(v.local_ids)
            for offset, i in enumerate(new):
                self._rows[int(local_ids[i])] = base + offset
            v.local_ids = np.concatenate([v.local_ids, local_ids[new]])
            v.first_seen = np.concatenate([v.first_seen, first_seen[new]])
            v.last_seen = np.concatenate([v.last_seen, last_seen[new]])
            v.bins = np.concatenate([v.bins, np.zeros((len(new), *shape), np.float32)])
            v.counts = np.concatenate([v.counts, counts[new]])
        rows = np.array([self._rows[int(t)] for t in local_ids], np.int64)
        v.first_seen[rows] = first_seen
        v.last_seen[rows] = last_seen
        v.counts[rows] = counts
        for row in rows.tolist():
            self._release(row)
        if isinstance(bins, FeatureBlock):
            block = self._next_block
            self._next_block += 1
            self._blocks[block] = [bins, len(rows)]
            for i, row in enumerate(rows.tolist()):
                self._pending[row] = (block, i)
        else:
            v.bins[rows] = bins
        return True

    def _release(self, row: int) -> None:
        """Forget the pending features of ``row`` (overwritten by a newer gallery)."""
        entry = self._pending.pop(row, None)
        if entry is not None:
            ref = self._blocks[entry[0]]
            ref[1] -= 1
            if ref[1] == 0:
                del self._blocks[entry[0]]

    def _materialize(self) -> None:
        """Decode every pending block once, into the rows whose latest gallery it holds."""
        if not self._pending:
            return
        assert self._view is not None
        by_block: dict[int, tuple[list[int], list[int]]] = {}
        for row, (block, i) in self._pending.items():
            rows, msg_rows = by_block.setdefault(block, ([], []))
            rows.append(row)
            msg_rows.append(i)
        for block, (rows, msg_rows) in sorted(by_block.items()):
            self._view.bins[rows] = self._blocks[block][0].decode()[msg_rows]
        self._pending, self._blocks = {}, {}

    def view(self, now: float) -> RemoteView | None:
        """Unexpired entries (``last_seen >= now - ttl``); expired ones are dropped."""
        v = self._view
        if v is None:
            return None
        self._materialize()
        keep = v.last_seen >= now - self.ttl
        if not keep.all():
            v = self._view = RemoteView(
                v.local_ids[keep],
                v.first_seen[keep],
                v.last_seen[keep],
                v.bins[keep],
                v.counts[keep],
            )
            self._rows = {int(t): i for i, t in enumerate(v.local_ids.tolist())}
        return v
