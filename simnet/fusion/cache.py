"""Galleries received from other nodes, cached per (sender, track) with their age.

A camera must be able to match a person it sees now with a track another camera ended
minutes ago (non-overlapping views), so received galleries are kept until they are
``ttl`` seconds older than the newest information, not replaced batch by batch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
    """Latest gallery of every track of one sender, expired after ``ttl`` seconds."""

    def __init__(self, ttl: float) -> None:
        self.ttl = ttl
        self.batch = -1
        self._rows: dict[int, int] = {}
        self._view: RemoteView | None = None

    def update(
        self,
        batch: int,
        local_ids: np.ndarray,
        first_seen: np.ndarray,
        last_seen: np.ndarray,
        bins: np.ndarray,
        counts: np.ndarray,
    ) -> bool:
        """Store a batch (ignored if not newer than the last one); returns whether it was used."""
        if batch <= self.batch:
            return False
        self.batch = batch
        v = self._view
        if v is None or v.bins.shape[1:] != bins.shape[1:]:
            self._rows = {}
            v = self._view = RemoteView(
                np.zeros(0, np.int64),
                np.zeros(0),
                np.zeros(0),
                np.zeros((0, *bins.shape[1:]), np.float32),
                np.zeros((0, bins.shape[1]), np.int64),
            )
        new = [i for i, tid in enumerate(local_ids.tolist()) if tid not in self._rows]
        if new:
            base = len(v.local_ids)
            for offset, i in enumerate(new):
                self._rows[int(local_ids[i])] = base + offset
            v.local_ids = np.concatenate([v.local_ids, local_ids[new]])
            v.first_seen = np.concatenate([v.first_seen, first_seen[new]])
            v.last_seen = np.concatenate([v.last_seen, last_seen[new]])
            v.bins = np.concatenate([v.bins, bins[new]])
            v.counts = np.concatenate([v.counts, counts[new]])
        rows = np.array([self._rows[int(t)] for t in local_ids], np.int64)
        v.first_seen[rows] = first_seen
        v.last_seen[rows] = last_seen
        v.bins[rows] = bins
        v.counts[rows] = counts
        return True

    def view(self, now: float) -> RemoteView | None:
        """Unexpired entries (``last_seen >= now - ttl``); expired ones are dropped."""
        v = self._view
        if v is None:
            return None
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
