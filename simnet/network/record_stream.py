"""Where a streamed ``messages`` table goes: Parquet row groups in send-time order.

:class:`~simnet.network.records.RecordTable` hands over, from time to time, a block of
rows that are final and that were all sent before every row still in memory or still to
come. A block sorted by ``(sent_at, id, dst)`` (stable in the order rows were added) and
appended after the previous blocks therefore gives exactly the table sorted at once at
the end of the run. The rows' add-order numbers go to a second file, so the network
summary can read the table back in the order it was recorded.

Why rows can leave memory early: a row changes (delivery, drop, retransmission) and new
rows of a message are added (relays, held copies released, retries) only through the
network's live objects for that message (queued or held transmissions, frames on air,
pending arrivals). The network keeps a weak set of its live messages; a message no
longer referenced anywhere can change nothing, so every row sent before the oldest live
message (and before now) is final and no row sent earlier can appear. A message held
forever (a link that never comes up, no TTL) keeps every later row in memory, as before.

The list of messages sent (:class:`IntendedLog`, what delivery ratios are counted
against) streams the same way, in send order.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from simnet.logs import MESSAGE_COLUMNS, ColumnLog, TableSink

FILE = "messages.parquet"
ROWS_FILE = "messages.rows.parquet"
SORT = ["sent_at", "id", "dst"]
#: Rows per row group of the messages file (None: :data:`simnet.logs.CHUNK_ROWS`).
ROW_GROUP_ROWS: int | None = None


class RecordStream:
    """The ``messages`` file of a run and the add-order number of each of its rows.

    Parameters
    ----------
    folder : Path
        Existing folder (the run's spool).
    extra : tuple of str
        Integer columns after the documented ones (``attempts`` on a shared medium).
    """

    def __init__(self, folder: Path, extra: tuple[str, ...] = ()) -> None:
        self.path = Path(folder) / FILE
        self.rows_path = Path(folder) / ROWS_FILE
        columns = {**MESSAGE_COLUMNS, **dict.fromkeys(extra, np.int64)}
        # dictionary pages for every column: the file a whole-table write gives
        sink = TableSink(self.path, dictionary_all=True)
        self.log = ColumnLog(columns, sink, chunk_rows=ROW_GROUP_ROWS)
        self.rows = ColumnLog({"row": np.int64}, TableSink(self.rows_path))
        self.closed = False
        self.last_sent = -np.inf  # latest send time written

    def write(self, block: pd.DataFrame) -> None:
        """Append ``block`` (the table's columns and ``row``, in add order) sorted by
        send time, message id and receiver.

        Raises
        ------
        RuntimeError
            If the block holds a row sent no later than one already written (the network
            broke the rule the stream relies on; the file would not be sorted).
        """
        self.write_columns({c: block[c].to_numpy() for c in [*self.log.columns, "row"]})

    def write_columns(self, block: dict[str, np.ndarray]) -> None:
        """:meth:`write` of a block given as columns (arrays of equal length): sorted by
        ``(sent_at, id, dst)``, stable, as :meth:`pandas.DataFrame.sort_values` sorts."""
        n = len(block["row"])
        if n == 0:
            return
        order = np.lexsort([block[c] for c in reversed(SORT)])  # stable, last key first
        sent = block["sent_at"][order]
        first, last = float(sent[0]), float(sent[-1])
        if not first > self.last_sent:
            raise RuntimeError(
                f"messages: a row sent at {first} s was recorded after rows sent until "
                f"{self.last_sent} s had been written"
            )
        self.last_sent = last
        self.log.append(n, **{c: block[c][order] for c in self.log.columns})
        self.rows.append(n, row=block["row"][order])

    def close(self) -> None:
        """Flush both files."""
        if not self.closed:
            self.log.close()
            self.rows.close()
            self.closed = True

    def in_row_order(self) -> pd.DataFrame:
        """The whole table in the order its rows were added (after :meth:`close`)."""
        frame = pd.read_parquet(self.path)
        rows = pd.read_parquet(self.rows_path)["row"].to_numpy(np.int64)
        return frame.iloc[np.argsort(rows, kind="stable")].reset_index(drop=True)


INTENDED_FILE = "intended.parquet"
INTENDED_COLUMNS = {
    "id": np.int64,
    "src": object,
    "dst": object,
    "kind": object,
    "recipients": np.int64,
}
#: Messages buffered as tuples before they go to the typed log.
INTENDED_BLOCK = 4096


class IntendedLog:
    """One row per message sent (id, src, final dst or "", kind, intended recipients).

    Sends append a tuple (cheap); every :data:`INTENDED_BLOCK` tuples move to a typed
    column log, in memory or, after :meth:`stream`, to a Parquet file.
    """

    def __init__(self) -> None:
        self._pending: list[tuple[int, str, str, str, int]] = []
        self._log = ColumnLog(INTENDED_COLUMNS)
        self.path: Path | None = None

    def append(self, row: tuple[int, str, str, str, int]) -> None:
        """Record one message sent."""
        self._pending.append(row)
        if len(self._pending) >= INTENDED_BLOCK:
            self._spill()

    def _spill(self) -> None:
        rows, self._pending = self._pending, []
        if rows:
            cols = dict(zip(INTENDED_COLUMNS, zip(*rows, strict=True), strict=True))
            self._log.append(len(rows), **{c: list(v) for c, v in cols.items()})

    def __len__(self) -> int:
        return len(self._log) + len(self._pending)

    def stream(self, folder: Path) -> None:
        """Write the rows to ``folder/intended.parquet`` from now on (before any spill)."""
        if len(self._log):
            raise RuntimeError("stream() must come before the first block of rows")
        self.path = Path(folder) / INTENDED_FILE
        self._log = ColumnLog(INTENDED_COLUMNS, TableSink(self.path))

    def close(self) -> None:
        """Write what is buffered (streamed log only)."""
        if self.path is not None:
            self._spill()
            self._log.close()

    def frame(self) -> pd.DataFrame:
        """Every row, in send order (a streamed log: after :meth:`close`)."""
        if self.path is not None:
            return pd.read_parquet(self.path)
        self._spill()
        return self._log.to_frame()
