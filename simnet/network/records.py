"""The ``messages`` table, stored column-wise while the run goes on.

One Python object per row would be tracked by the cyclic garbage collector, whose
full collections then grow with the run. Here a row is an index into plain lists:
the fields shared by every receiver of one transmission (id, src, kind, bytes,
hops, sent_at, via) are one tuple referenced by all its rows, and the per-row
fields are lists of strings, floats and ints. A broadcast heard by k neighbours
adds its k rows with six C-level ``list.extend`` calls.

Rows keep their index for the whole run (the network writes a row's outcome through
it), but with :meth:`RecordTable.stream` the lists only hold a *window*: rows whose
message can no longer change or add rows (see :mod:`simnet.network.record_stream`)
leave the window, in send-time order, for a Parquet file.
:class:`RecordTable` is also a read-only sequence of
:class:`~simnet.network.base.MessageRecord` snapshots (of the rows still in memory).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import fields
from itertools import repeat
from pathlib import Path
from typing import Any, overload

import numpy as np
import pandas as pd

from simnet.network.base import MessageRecord

COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(MessageRecord))
#: Fields shared by all rows of one transmission, in this order.
META: tuple[str, ...] = ("id", "src", "kind", "bytes", "hops", "sent_at", "via")
Meta = tuple[int, str, str, int, int, float, str]
_NAN = float("nan")
_SENT_AT = META.index("sent_at")
_DTYPES = {
    "id": "int64",
    "bytes": "int64",
    "hops": "int64",
    "tx": "int64",
    "sent_at": "float64",
    "delivered_at": "float64",
}
#: Smallest window (rows in memory) at which a streamed table tries to write rows out
#: (or :data:`simnet.logs.CHUNK_ROWS` if smaller).
WINDOW_ROWS = 4096


def _head(column: list[Any], k: int) -> list[Any]:
    """The first ``k`` stored items of a column (a plain list slice, also of a
    :class:`RowColumn`)."""
    return list.__getitem__(column, slice(0, k))


def _column(values: Sequence[Any], dtype: str | None) -> np.ndarray:
    """A column's values as an array of ``dtype`` (None: an object array)."""
    if dtype is not None:
        return np.array(values, dtype=dtype)
    out = np.empty(len(values), object)
    out[:] = values
    return out


class RowColumn(list):  # type: ignore[type-arg]
    """A list indexed by absolute row number: item ``i`` is stored at ``i - base``.

    Rows below ``base`` have been written out; reading or writing one is an error
    (never a silent wrap-around to the end of the list). Slices, iteration and
    ``len`` see the stored rows only.
    """

    __slots__ = ("base",)

    def __init__(self) -> None:
        super().__init__()
        self.base = 0

    def __getitem__(self, i: Any) -> Any:
        if i.__class__ is slice:
            return list.__getitem__(self, i)
        j = i - self.base
        if j < 0 or i < 0:
            raise IndexError(f"row {i} is not in memory (rows from {self.base})")
        return list.__getitem__(self, j)

    def __setitem__(self, i: Any, value: Any) -> None:
        if i.__class__ is slice:
            list.__setitem__(self, i, value)
            return
        j = i - self.base
        if j < 0 or i < 0:
            raise IndexError(f"row {i} is not in memory (rows from {self.base})")
        list.__setitem__(self, j, value)

    def drop_head(self, k: int) -> None:
        """Forget the first ``k`` stored rows."""
        del self[:k]
        self.base += k


class RecordTable(Sequence[MessageRecord]):
    """Append-only message rows with mutable outcome columns.

    Attributes
    ----------
    meta : RowColumn of tuple
        Per row, the shared ``(id, src, kind, bytes, hops, sent_at, via)``.
    dst : RowColumn of str
        Receiving node per row.
    delivered_at : RowColumn of float
        Arrival time per row, s (NaN until delivered).
    dropped_reason : RowColumn of str
        ``""`` or one of :data:`~simnet.network.base.DROP_REASONS`.
    tx : RowColumn of int
        Transmission id per row (-1 while the copy has not gone on air).
    attempts : RowColumn of int
        Times this copy was put on air (retransmissions of a unicast on a shared
        channel); written as a column only when ``with_attempts``.
    """

    def __init__(self, with_attempts: bool = False) -> None:
        self.with_attempts = with_attempts
        self.attempts = RowColumn()
        self.meta = RowColumn()
        self.dst = RowColumn()
        self.delivered_at = RowColumn()
        self.dropped_reason = RowColumn()
        self.tx = RowColumn()
        self._cols = (self.meta, self.dst, self.delivered_at, self.dropped_reason, self.tx)
        self._cols += (self.attempts,)
        self.stream_out: Any = None  # a RecordStream once streaming
        self._horizon: Callable[[], float] | None = None
        self._window = self._flush_at = WINDOW_ROWS

    # --- appending ------------------------------------------------------------------------

    def add(self, meta: Meta, dst: str, tx: int) -> int:
        """Append one row (not delivered, not dropped); returns its index."""
        row = len(self)
        self.meta.append(meta)
        self.dst.append(dst)
        self.delivered_at.append(_NAN)
        self.dropped_reason.append("")
        self.tx.append(tx)
        self.attempts.append(1)
        if self._horizon is not None and len(self.dst) >= self._flush_at:
            self._write_out(self._horizon())
        return row

    def add_many(self, meta: Meta, dsts: list[str], tx: int) -> int:
        """Append one row per receiver of one transmission; returns the first index."""
        row, k = len(self), len(dsts)
        self.meta.extend(repeat(meta, k))
        self.dst.extend(dsts)
        self.delivered_at.extend(repeat(_NAN, k))
        self.dropped_reason.extend(repeat("", k))
        self.tx.extend(repeat(tx, k))
        self.attempts.extend(repeat(1, k))
        if self._horizon is not None and len(self.dst) >= self._flush_at:
            self._write_out(self._horizon())
        return row

    # --- streaming ------------------------------------------------------------------------

    def stream(self, folder: Path, horizon: Callable[[], float]) -> None:
        """Write rows out to ``folder/messages.parquet`` while the run goes.

        Parameters
        ----------
        folder : Path
            Existing folder (the run's spool).
        horizon : callable
            ``horizon()`` → time ``h``, s, such that every row sent before ``h`` is final
            and no row sent before ``h`` will be added.
        """
        from simnet import logs
        from simnet.network.record_stream import RecordStream

        self._window = min(WINDOW_ROWS, logs.CHUNK_ROWS)
        extra = ("attempts",) if self.with_attempts else ()
        self.stream_out = RecordStream(Path(folder), extra)
        self._horizon = horizon
        self._write_out(horizon())

    def _write_out(self, horizon: float) -> None:
        """Write the longest head of the window whose rows were all sent before every row
        after it and before ``horizon``; then rows written stay in send-time order."""
        n = len(self.dst)
        if n:
            sent = np.fromiter((m[_SENT_AT] for m in self.meta), np.float64, n)
            head_max = np.maximum.accumulate(sent)
            tail_min = np.minimum.accumulate(sent[::-1])[::-1]
            bound = np.minimum(np.append(tail_min[1:], np.inf), horizon)
            ok = np.flatnonzero(head_max < bound)
            k = int(ok[-1]) + 1 if len(ok) else 0
            if k:
                self.stream_out.write_columns(self._head_columns(k))
                for col in self._cols:
                    col.drop_head(k)
        self._flush_at = max(self._window, 2 * len(self.dst))

    def _head_columns(self, k: int) -> dict[str, np.ndarray]:
        """The first ``k`` stored rows as columns (numbers in their table dtype, strings
        as object arrays), plus their absolute ``row`` numbers."""
        head = list.__getitem__(self.meta, slice(0, k))
        shared = dict(zip(META, zip(*head, strict=True), strict=True))
        cols: dict[str, np.ndarray] = {}
        for name in COLUMNS:
            values = shared[name] if name in shared else _head(getattr(self, name), k)
            cols[name] = _column(values, _DTYPES.get(name))
        if self.with_attempts:
            cols["attempts"] = _column(_head(self.attempts, k), "int64")
        cols["row"] = np.arange(self.dst.base, self.dst.base + k, dtype=np.int64)
        return cols

    def _head_frame(self, k: int) -> pd.DataFrame:
        """The first ``k`` stored rows as a frame (plus their absolute ``row`` numbers)."""
        return pd.DataFrame(self._head_columns(k))

    def close(self) -> None:
        """End of the run: every row is final; write the rest and close the files."""
        if self.stream_out is None:
            return
        self._write_out(np.inf)
        self.stream_out.close()
        self._horizon = None

    # --- reading --------------------------------------------------------------------------

    def __len__(self) -> int:
        return self.dst.base + len(self.dst)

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
        return (self._record(i) for i in range(self.dst.base, len(self)))

    def column(self, name: str) -> list:  # type: ignore[type-arg]
        """Values of column ``name`` (a field of :class:`MessageRecord`) of the stored rows."""
        if name in META:
            k = META.index(name)
            return [m[k] for m in self.meta]
        return list(getattr(self, name))

    def to_frame(self) -> pd.DataFrame:
        """All rows in the order they were added, the :class:`MessageRecord` fields as
        columns (a streamed table is read back from its file after :meth:`close`)."""
        if self.stream_out is not None:
            if self._horizon is not None:
                raise RuntimeError("a streamed messages table is read after close()")
            return self.stream_out.in_row_order()
        frame = pd.DataFrame({c: self.column(c) for c in COLUMNS}, columns=list(COLUMNS))
        frame = frame.astype(_DTYPES)
        if self.with_attempts:
            frame["attempts"] = pd.Series(self.attempts, dtype="int64")
        return frame
