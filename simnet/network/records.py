"""The ``messages`` table, stored column-wise while the run goes on.

One Python object per row would be tracked by the cyclic garbage collector, whose
full collections then grow with the run. Here a row is an index into plain lists:
the fields shared by every receiver of one transmission (id, src, kind, bytes,
hops, sent_at, via) are one tuple referenced by all its rows, and the per-row
fields are lists of strings, floats and ints. A broadcast heard by k neighbours
adds its k rows with five C-level ``list.extend`` calls.
:class:`RecordTable` is also a read-only sequence of
:class:`~simnet.network.base.MessageRecord` snapshots.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import fields
from itertools import repeat
from typing import overload

import pandas as pd

from simnet.network.base import MessageRecord

COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(MessageRecord))
#: Fields shared by all rows of one transmission, in this order.
META: tuple[str, ...] = ("id", "src", "kind", "bytes", "hops", "sent_at", "via")
Meta = tuple[int, str, str, int, int, float, str]
_NAN = float("nan")
_DTYPES = {
    "id": "int64",
    "bytes": "int64",
    "hops": "int64",
    "tx": "int64",
    "sent_at": "float64",
    "delivered_at": "float64",
}


class RecordTable(Sequence[MessageRecord]):
    """Append-only message rows with mutable outcome columns.

    Attributes
    ----------
    meta : list of tuple
        Per row, the shared ``(id, src, kind, bytes, hops, sent_at, via)``.
    dst : list of str
        Receiving node per row.
    delivered_at : list of float
        Arrival time per row, s (NaN until delivered).
    dropped_reason : list of str
        ``""`` or one of :data:`~simnet.network.base.DROP_REASONS`.
    tx : list of int
        Transmission id per row (-1 while the copy has not gone on air).
    attempts : list of int
        Times this copy was put on air (retransmissions of a unicast on a shared
        channel); written as a column only when ``with_attempts``.
    """

    def __init__(self, with_attempts: bool = False) -> None:
        self.with_attempts = with_attempts
        self.attempts: list[int] = []
        self.meta: list[Meta] = []
        self.dst: list[str] = []
        self.delivered_at: list[float] = []
        self.dropped_reason: list[str] = []
        self.tx: list[int] = []

    def add(self, meta: Meta, dst: str, tx: int) -> int:
        """Append one row (not delivered, not dropped); returns its index."""
        row = len(self.dst)
        self.meta.append(meta)
        self.dst.append(dst)
        self.delivered_at.append(_NAN)
        self.dropped_reason.append("")
        self.tx.append(tx)
        self.attempts.append(1)
        return row

    def add_many(self, meta: Meta, dsts: list[str], tx: int) -> int:
        """Append one row per receiver of one transmission; returns the first index."""
        row, k = len(self.dst), len(dsts)
        self.meta.extend(repeat(meta, k))
        self.dst.extend(dsts)
        self.delivered_at.extend(repeat(_NAN, k))
        self.dropped_reason.extend(repeat("", k))
        self.tx.extend(repeat(tx, k))
        self.attempts.extend(repeat(1, k))
        return row

    def __len__(self) -> int:
        return len(self.dst)

    def _record(self, i: int) -> MessageRecord:
        mid, src, kind, nbytes, hops, sent_at, via = self.meta[i]
        return MessageRecord(
            mid,
            src,
            self.dst[i],
            kind,
            nbytes,
            hops,
            sent_at,
            self.delivered_at[i],
            self.dropped_reason[i],
            via,
            self.tx[i],
        )

    @overload
    def __getitem__(self, i: int) -> MessageRecord: ...
    @overload
    def __getitem__(self, i: slice) -> list[MessageRecord]: ...
    def __getitem__(self, i: int | slice) -> MessageRecord | list[MessageRecord]:
        if isinstance(i, slice):
            return [self._record(k) for k in range(*i.indices(len(self)))]
        if i < 0:
            i += len(self)
        if not 0 <= i < len(self):
            raise IndexError(i)
        return self._record(i)

    def __iter__(self) -> Iterator[MessageRecord]:
        return (self._record(i) for i in range(len(self)))

    def column(self, name: str) -> list:
        """All values of column ``name`` (a field of :class:`MessageRecord`)."""
        if name in META:
            k = META.index(name)
            return [m[k] for m in self.meta]
        return list(getattr(self, name))

    def to_frame(self) -> pd.DataFrame:
        """The rows as a DataFrame with the :class:`MessageRecord` fields as columns."""
        frame = pd.DataFrame({c: self.column(c) for c in COLUMNS}, columns=list(COLUMNS))
        frame = frame.astype(_DTYPES)
        if self.with_attempts:
            frame["attempts"] = pd.Series(self.attempts, dtype="int64")
        return frame
