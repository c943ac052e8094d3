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


def _appended(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.concatenate([a, b])`` (a new array of their common dtype), without the call's
    overhead when ``a`` is empty."""
    if len(a):
        return np.concatenate([a, b])
    return b.astype(np.result_type(a, b))  # a copy, as concatenate makes


class GalleryCache:
    """Latest gallery of every track of one sender, expired after ``ttl`` seconds.

    Feature vectors may arrive still encoded (a :class:`~simnet.fusion.messages.FeatureBlock`):
    they are decoded only when :meth:`view` needs them, and only for the tracks whose latest
    gallery is in that message (a message all of whose tracks were updated again before
    being viewed is never decoded).

    Per cache row, ``_pend_block`` names the pending block holding that row's latest
    features (-1: none, the row's ``bins`` are current) and ``_pend_index`` the row in that
    message; ``_blocks`` maps a block id to ``[block, rows still pointing at it]``. The
    ``bins`` array grows to the cached tracks only when features are written into it (an
    eager update, or a view), so a cache never viewed holds no decoded features.
    """

    def __init__(self, ttl: float) -> None:
        self.ttl = ttl
        self.batch = -1
        self._rows: dict[int, int] = {}
        self._view: RemoteView | None = None
        self._pend_block = np.zeros(0, np.int64)
        self._pend_index = np.zeros(0, np.int64)
        self._blocks: dict[int, list[Any]] = {}  # id -> [block, rows still pointing at it]
        self._next_block = 0
        # the track ids (bytes) of the last batch and their rows: senders mostly repeat them
        self._last_ids: bytes | None = None
        self._last_rows = np.zeros(0, np.int64)
        # the wire records of the last batch stored (FeatureBlock.records), while its
        # rows and values stand as it left them; None otherwise
        self._records: bytes | None = None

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
            v = self._clear(shape)
        rows = self._rows_of(v, local_ids, first_seen, last_seen, counts)
        v.first_seen[rows] = first_seen
        v.last_seen[rows] = last_seen
        v.counts[rows] = counts
        if self._blocks:  # else no row has pending features
            self._release(self._pend_block[rows])
        if isinstance(bins, FeatureBlock):
            block = self._next_block
            self._next_block += 1
            self._blocks[block] = [bins, len(rows)]
            self._pend_block[rows] = block
            self._pend_index[rows] = np.arange(len(rows))
            self._records = bins.records
        else:
            self._pend_block[rows] = -1
            self._grow_bins(v)
            v.bins[rows] = bins
            self._records = None
        return True

    def renew(self, batch: int, block: FeatureBlock) -> bool | None:
        """Store a batch whose wire records equal the last batch's (:attr:`FeatureBlock.records`:
        the same tracks, lifetimes and counts): only its features are new. Returns None when
        the records differ (use :meth:`update`), else as :meth:`update` (False: stale).

        The same as :meth:`update` with the decoded message: the rows and the values it
        would write are those the last batch left.
        """
        if self._records is None or block.records != self._records:
            return None
        if batch <= self.batch:
            return False
        self.batch = batch
        rows = self._last_rows
        last = self._blocks.get(self._next_block - 1)
        covered = last is not None and last[1] == len(rows)
        if covered:  # the last batch's block still holds every row, in message order
            del self._blocks[self._next_block - 1]
        else:
            self._release(self._pend_block[rows])
        new = self._next_block
        self._next_block += 1
        self._blocks[new] = [block, len(rows)]
        self._pend_block[rows] = new
        if not covered:
            self._pend_index[rows] = np.arange(len(rows))
        return True

    @staticmethod
    def _grow_bins(v: RemoteView) -> None:
        """Extend ``v.bins`` with zero rows up to the number of cached tracks."""
        missing = len(v.local_ids) - len(v.bins)
        if missing > 0:
            v.bins = np.concatenate([v.bins, np.zeros((missing, *v.bins.shape[1:]), np.float32)])

    def _clear(self, shape: tuple[int, ...]) -> RemoteView:
        """Start empty with galleries of ``shape`` ``(L, D)``."""
        self._rows = {}
        self._blocks = {}
        self._pend_block = np.zeros(0, np.int64)
        self._pend_index = np.zeros(0, np.int64)
        self._last_ids = None
        self._records = None
        v = self._view = RemoteView(
            np.zeros(0, np.int64),
            np.zeros(0),
            np.zeros(0),
            np.zeros((0, *shape), np.float32),
            np.zeros((0, shape[0]), np.int64),
        )
        return v

    def _rows_of(
        self,
        v: RemoteView,
        local_ids: np.ndarray,
        first_seen: np.ndarray,
        last_seen: np.ndarray,
        counts: np.ndarray,
    ) -> np.ndarray:
        """Cache rows ``(k,)`` of ``local_ids``, new tracks appended at the end (the same
        array as last time when the ids are the last batch's; never modified). Their bins
        are not allocated here (see :meth:`_grow_bins`)."""
        key = local_ids.tobytes()
        if key == self._last_ids:
            return self._last_rows
        tids = local_ids.tolist()
        new = [i for i, tid in enumerate(tids) if tid not in self._rows]
        if new:
            base = len(v.local_ids)
            for offset, i in enumerate(new):
                self._rows[tids[i]] = base + offset
            pick = slice(None) if len(new) == len(tids) else new  # all new: no index copy
            v.local_ids = _appended(v.local_ids, local_ids[pick])
            v.first_seen = _appended(v.first_seen, first_seen[pick])
            v.last_seen = _appended(v.last_seen, last_seen[pick])
            v.counts = _appended(v.counts, counts[pick])
            none = np.full(len(new), -1, np.int64)
            self._pend_block = _appended(self._pend_block, none)
            self._pend_index = _appended(self._pend_index, none)
        rows = np.array([self._rows[t] for t in tids], np.int64)
        self._last_ids, self._last_rows = key, rows
        return rows

    def _release(self, blocks: np.ndarray) -> None:
        """Forget pending features of rows that point at ``blocks`` (-1: none), overwritten
        by a newer gallery; a block no row points at any more is dropped."""
        for block in blocks[blocks >= 0].tolist():
            ref = self._blocks[block]
            ref[1] -= 1
            if ref[1] == 0:
                del self._blocks[block]

    def _materialize(self) -> None:
        """Decode every pending block once, into the rows whose latest gallery it holds."""
        assert self._view is not None
        self._grow_bins(self._view)
        if not self._blocks:
            return
        rows = np.flatnonzero(self._pend_block >= 0)
        of_row, index = self._pend_block[rows], self._pend_index[rows]
        for block in sorted(self._blocks):
            mine = of_row == block
            self._view.bins[rows[mine]] = self._blocks[block][0].decode()[index[mine]]
        self._blocks = {}
        self._pend_block[:] = -1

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
            self._pend_block = np.full(len(v.local_ids), -1, np.int64)
            self._pend_index = np.full(len(v.local_ids), -1, np.int64)
            self._last_ids = None
            self._records = None
        return v
