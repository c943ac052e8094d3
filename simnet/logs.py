"""Append-only columnar logs that become the run's tables."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from simnet.table_split import CameraSplit, parquet_cameras, row_group_batches

CHUNK_ROWS = 1 << 16
"""Rows per buffer chunk (and per Parquet row group when a log streams to a file)."""


class ColumnLog:
    """Rows appended in blocks, kept in growable typed column buffers.

    Numeric columns are filled into preallocated chunks of :data:`CHUNK_ROWS` rows (a scalar
    is written into its slice, never expanded with ``np.full``); string columns (dtype
    ``object``) are dictionary-encoded as ``int32`` codes. With a ``sink`` every full chunk
    is written to it as one Parquet row group and freed, so a log's memory stays bounded by
    one chunk whatever the run length.

    Parameters
    ----------
    columns : dict
        Column name → numpy dtype (``object`` for strings). Fixes column order and types.
    sink : TableSink, optional
        Where full chunks go; None keeps them in memory for :meth:`to_frame`.
    chunk_rows : int, optional
        Rows per chunk (default :data:`CHUNK_ROWS`).
    """

    def __init__(
        self,
        columns: dict[str, Any],
        sink: TableSink | None = None,
        chunk_rows: int | None = None,
    ) -> None:
        self.columns = dict(columns)
        self.sink = sink
        self.chunk_rows = int(CHUNK_ROWS if chunk_rows is None else chunk_rows)
        self._codes: dict[str, dict[Any, int]] = {
            c: {} for c, t in self.columns.items() if t is object
        }
        self._values: dict[str, list[Any]] = {c: [] for c in self._codes}
        self._chunks: list[dict[str, np.ndarray]] = []
        self._buf: dict[str, np.ndarray] | None = None  # allocated at the first row
        self._fill = 0
        self._rows = 0

    def _new_chunk(self) -> dict[str, np.ndarray]:
        return {
            c: np.empty(self.chunk_rows, np.int32 if t is object else t)
            for c, t in self.columns.items()
        }

    def _code(self, name: str, value: Any) -> int:
        table = self._codes[name]
        code = table.get(value)
        if code is None:
            code = table[value] = len(table)
            self._values[name].append(value)
        return code

    def append(self, n: int, **values: Any) -> None:
        """Append ``n`` rows; each value is an array of length ``n`` or a scalar broadcast to it."""
        if n == 0:
            return
        missing = set(self.columns) - set(values)
        if missing:
            raise KeyError(f"missing columns {sorted(missing)}")
        cols: dict[str, Any] = {}
        for name, dtype in self.columns.items():
            v = values[name]
            if np.ndim(v) == 0:
                cols[name] = self._code(name, v) if dtype is object else v
                continue
            if dtype is object:
                arr = np.array([self._code(name, x) for x in v], np.int32)
            else:
                arr = np.asarray(v, dtype=dtype)
            if len(arr) != n:
                raise ValueError(f"column {name}: {len(arr)} values for {n} rows")
            cols[name] = arr
        done = 0
        while done < n:
            if self._buf is None:
                self._buf = self._new_chunk()
            take = min(n - done, self.chunk_rows - self._fill)
            a, b = self._fill, self._fill + take
            for name, v in cols.items():
                self._buf[name][a:b] = v if np.ndim(v) == 0 else v[done : done + take]
            self._fill = b
            done += take
            if self._fill == self.chunk_rows:
                self._flush()
        self._rows += n

    def _flush(self) -> None:
        """Hand the current chunk to the sink (or keep it) and start a new one."""
        if self._fill == 0 or self._buf is None:
            return
        chunk = {c: a[: self._fill] for c, a in self._buf.items()}
        if self.sink is not None and self.sink.started and self._plain_strings():
            self.sink.write_arrow(self._arrow(chunk))  # no pandas, no Python strings
        elif self.sink is not None:
            self.sink.write(self._decoded(chunk))  # the first block fixes the file's schema
        else:
            self._chunks.append({c: a.copy() for c, a in chunk.items()})
        self._buf = None if self._fill == self.chunk_rows else self._buf
        self._fill = 0

    def _decoded(self, chunk: dict[str, np.ndarray]) -> pd.DataFrame:
        data = {}
        for name in self.columns:
            a = chunk[name]
            if name in self._codes:
                lookup = np.empty(len(self._values[name]), object)
                lookup[:] = self._values[name]
                a = lookup[a]
            data[name] = a
        return pd.DataFrame(data)

    def _plain_strings(self) -> bool:
        """Whether every coded value is a ``str`` (what the Arrow path writes)."""
        return all(isinstance(v, str) for vals in self._values.values() for v in vals)

    def _arrow(self, chunk: dict[str, np.ndarray]) -> dict[str, pa.Array]:
        """A chunk as Arrow arrays: numbers as they are, coded strings decoded by Arrow."""
        out: dict[str, pa.Array] = {}
        for name in self.columns:
            a = chunk[name]
            if name in self._codes:
                values = pa.array(self._values[name])
                out[name] = pa.DictionaryArray.from_arrays(pa.array(a), values).cast(values.type)
            else:
                out[name] = pa.array(a)
        return out

    def __len__(self) -> int:
        return self._rows

    def close(self) -> None:
        """Write what is buffered to the sink and close it (streamed logs only)."""
        if self.sink is None:
            return
        if self._rows == 0:
            self.sink.write(self._empty())
        self._flush()
        self.sink.close()

    def _empty(self) -> pd.DataFrame:
        return pd.DataFrame({n: np.zeros(0, dtype=t) for n, t in self.columns.items()})

    def to_frame(self) -> pd.DataFrame:
        """The log as a DataFrame with the declared dtypes (strings as ``object``)."""
        if self.sink is not None:
            raise RuntimeError("a streamed log is read back from its file, not from memory")
        parts = [*self._chunks]
        if self._fill and self._buf is not None:
            parts.append({c: a[: self._fill] for c, a in self._buf.items()})
        if not parts:
            return self._empty()
        merged = {c: np.concatenate([p[c] for p in parts]) for c in self.columns}
        return self._decoded(merged)


class TableSink:
    """A Parquet file written one row group at a time (zstd, no index).

    The schema is fixed by the first block, so every row group has the same column types
    (and the same pandas metadata) as a table written at once by
    :func:`simnet.outputs.write_table`. Dictionary pages are tried for string columns only,
    or for every column with ``dictionary_all`` (as a whole-table write does: a table that
    fits one row group is then the same file).
    """

    def __init__(self, path: Path, dictionary_all: bool = False) -> None:
        self.path = Path(path)
        self.dictionary_all = dictionary_all
        self._writer: pq.ParquetWriter | None = None
        self._schema: pa.Schema | None = None

    @property
    def started(self) -> bool:
        """Whether the schema is fixed (a first block was written)."""
        return self._schema is not None

    def write(self, df: pd.DataFrame) -> None:
        """Append ``df`` as one row group."""
        if self._schema is None:
            table = pa.Table.from_pandas(df, preserve_index=False)
            self._schema = table.schema
            # dictionary pages only for strings: numbers rarely repeat enough to pay for the
            # attempt (3x slower writes of the float columns, and larger files)
            strings = [f.name for f in self._schema if pa.types.is_string(f.type)]
            use: bool | list[str] = True if self.dictionary_all else strings
            self._writer = pq.ParquetWriter(
                self.path, self._schema, compression="zstd", use_dictionary=use
            )
        else:
            table = pa.Table.from_pandas(df, schema=self._schema, preserve_index=False)
        assert self._writer is not None
        self._writer.write_table(table)

    def write_arrow(self, columns: dict[str, pa.Array]) -> None:
        """Append Arrow ``columns`` (every column of the schema) as one row group; the
        schema must be fixed already (:meth:`write` of a first block)."""
        assert self._schema is not None and self._writer is not None
        arrays = [columns[f.name] for f in self._schema]
        self._writer.write_table(pa.Table.from_arrays(arrays, schema=self._schema))

    def close(self) -> None:
        if self._writer is not None:
            self._writer.close()
            self._writer = None


TRUTH_COLUMNS = {
    "camera": object,
    "frame": np.int64,
    "time": np.float64,
    "person_id": np.int64,
    "left": np.float64,
    "top": np.float64,
    "width": np.float64,
    "height": np.float64,
    "visibility": np.float64,
    "x": np.float64,
    "y": np.float64,
}
DETECTION_COLUMNS = {
    "camera": object,
    "frame": np.int64,
    "time": np.float64,
    "det_index": np.int64,
    "left": np.float64,
    "top": np.float64,
    "width": np.float64,
    "height": np.float64,
    "score": np.float64,
    "person_id": np.int64,
}
TRACK_COLUMNS = {
    "camera": object,
    "frame": np.int64,
    "time": np.float64,
    "track_id": np.int64,
    "global_id": np.int64,
    "left": np.float64,
    "top": np.float64,
    "width": np.float64,
    "height": np.float64,
}
WORLD_COLUMNS = {
    "time": np.float64,
    "person_id": np.int64,
    "x": np.float64,
    "y": np.float64,
    "heading": np.float64,
}
PLATFORM_COLUMNS = {
    "time": np.float64,
    "sensor": object,
    "x": np.float64,
    "y": np.float64,
    "z": np.float64,
    "yaw": np.float64,
    "pitch": np.float64,
    "roll": np.float64,
    "est_x": np.float64,
    "est_y": np.float64,
    "est_z": np.float64,
    "est_yaw": np.float64,
    "est_pitch": np.float64,
    "est_roll": np.float64,
}
GROUND_COLUMNS = {
    "camera": object,
    "frame": np.int64,
    "time": np.float64,
    "track_id": np.int64,
    "x": np.float64,
    "y": np.float64,
}
MESSAGE_COLUMNS = {
    "id": np.int64,
    "src": object,
    "dst": object,
    "kind": object,
    "bytes": np.int64,
    "hops": np.int64,
    "sent_at": np.float64,
    "delivered_at": np.float64,
    "dropped_reason": object,
    "via": object,
    "tx": np.int64,
}


STREAMED = ("truth", "detections", "tracks", "world", "platforms")
"""Logs that stream to Parquet files when :class:`RunLogs` is given a spool folder (and
``ground`` when the run records ground positions: :attr:`RunLogs.streamed`)."""


class RunLogs:
    """All of a run's logs.

    Parameters
    ----------
    spool : Path, optional
        Folder where each log streams to ``<name>.parquet`` (``tracks`` to
        ``tracks.partial.parquet``: the engine adds the final labels at the end); None keeps
        every log in memory.
    """

    def __init__(self, spool: Path | None = None, ground: bool = False) -> None:
        self.spool = None if spool is None else Path(spool)
        specs = {
            "truth": TRUTH_COLUMNS,
            "detections": DETECTION_COLUMNS,
            "tracks": TRACK_COLUMNS,
            "world": WORLD_COLUMNS,
            "platforms": PLATFORM_COLUMNS,
        }
        if ground:
            specs["ground"] = GROUND_COLUMNS
        self.streamed: tuple[str, ...] = tuple(specs)
        for name, columns in specs.items():
            sink = None if self.spool is None else TableSink(self.spool / spool_name(name))
            setattr(self, name, ColumnLog(columns, sink))
        if not ground:  # in memory, never written (ground positions of image trackers)
            self.ground = ColumnLog(GROUND_COLUMNS)
        self.truth: ColumnLog
        self.detections: ColumnLog
        self.tracks: ColumnLog
        self.world: ColumnLog
        self.platforms: ColumnLog
        self.ground: ColumnLog

    def close(self) -> None:
        """Flush and close every streamed log."""
        for name in self.streamed:
            getattr(self, name).close()


def spool_name(name: str) -> str:
    """File name a streamed log is written to."""
    return "tracks.partial.parquet" if name == "tracks" else f"{name}.parquet"


def boxes_columns(boxes: np.ndarray) -> dict[str, np.ndarray]:
    """``(n, 4)`` ltwh boxes → the four table columns."""
    return {"left": boxes[:, 0], "top": boxes[:, 1], "width": boxes[:, 2], "height": boxes[:, 3]}


def messages_frame(records: list[Any]) -> pd.DataFrame:
    """The ``messages`` table from :class:`~simnet.network.base.MessageRecord` objects."""
    log = ColumnLog(MESSAGE_COLUMNS)
    if records:
        cols = {c: [getattr(r, c) for r in records] for c in MESSAGE_COLUMNS}
        log.append(len(records), **cols)
    return log.to_frame()


def _camera_rows(path: Path, columns: list[str] | None, camera: str) -> pd.DataFrame:
    """One camera's rows of a Parquet table, in table order, reading one batch at a time
    (memory: the result and one batch, not the whole table)."""
    source = pq.ParquetFile(path)
    names = source.schema_arrow.names if columns is None else list(columns)
    read = names if "camera" in names else [*names, "camera"]
    parts = []
    for batch in row_group_batches(source, CHUNK_ROWS, read):
        mask = pc.equal(batch.column("camera"), camera)
        if pc.any(mask).as_py():
            parts.append(batch.filter(mask).select(names))
    if not parts:
        return source.schema_arrow.empty_table().select(names).to_pandas()
    return pa.Table.from_batches(parts).to_pandas()


class TableStore(Mapping[str, pd.DataFrame]):
    """A run's tables: some in memory, the streamed ones read from their Parquet files.

    ``store[name]`` reads a file table on each access (nothing is cached, so memory is only
    held by the caller); :meth:`read` reads selected columns or one camera's rows.
    """

    def __init__(
        self,
        memory: dict[str, pd.DataFrame],
        files: dict[str, Path],
        scratch: Path | None = None,
    ) -> None:
        self.memory = dict(memory)
        self.files = dict(files)
        self.scratch = None if scratch is None else Path(scratch)
        self._splits: dict[str, CameraSplit] = {}

    def __getitem__(self, name: str) -> pd.DataFrame:
        if name in self.memory:
            return self.memory[name]
        return pd.read_parquet(self.files[name])

    def __iter__(self) -> Iterator[str]:
        return iter([*self.memory, *(n for n in self.files if n not in self.memory)])

    def __len__(self) -> int:
        return len(set(self.memory) | set(self.files))

    def read(
        self, name: str, columns: list[str] | None = None, camera: str | None = None
    ) -> pd.DataFrame:
        """Columns of a table, optionally only the rows of one ``camera``."""
        if name in self.memory:
            df = self.memory[name]
            if camera is not None:
                df = df[df["camera"] == camera]
            return df if columns is None else df[columns]
        if camera is None:
            return pd.read_parquet(self.files[name], columns=columns)
        split = self._split(name)
        if split is None:
            return _camera_rows(self.files[name], columns, camera)
        names = split.schema.names if columns is None else list(columns)
        return split.read(camera, names).to_pandas()

    def cameras(self, name: str) -> list[str]:
        """The distinct ``camera`` values of a table, sorted (file tables: one batch at a
        time, or the per-camera split's list)."""
        if name in self.memory:
            return sorted(self.memory[name]["camera"].astype(str).unique().tolist())
        split = self._split(name)
        if split is not None:
            return sorted(split.files)
        return parquet_cameras(pq.ParquetFile(self.files[name]))

    def batches(
        self, name: str, columns: list[str], camera: str, rows: int = CHUNK_ROWS
    ) -> Iterator[pd.DataFrame]:
        """One camera's rows of a table, in table order, ``rows`` at a time (memory: one
        batch, whatever the table's length); at least one (possibly empty) frame."""
        empty = True
        for batch in self._camera_batches(name, columns, camera, rows):
            empty = False
            yield batch
        if empty:
            yield self._empty(name, columns)

    def _camera_batches(
        self, name: str, columns: list[str], camera: str, rows: int
    ) -> Iterator[pd.DataFrame]:
        if name in self.memory:
            df = self.memory[name]
            df = df[df["camera"] == camera][columns]
            for start in range(0, len(df), rows):
                yield df.iloc[start : start + rows]
            return
        split = self._split(name)
        if split is not None:
            for batch in split.batches(camera, columns, rows):
                yield batch.to_pandas()
            return
        read = columns if "camera" in columns else [*columns, "camera"]
        source = pq.ParquetFile(self.files[name])
        for batch in row_group_batches(source, rows, read):
            mask = pc.equal(batch.column("camera"), camera)
            if pc.any(mask).as_py():
                yield batch.filter(mask).select(columns).to_pandas()

    def _empty(self, name: str, columns: list[str]) -> pd.DataFrame:
        if name in self.memory:
            return self.memory[name][columns].iloc[:0]
        schema = pq.ParquetFile(self.files[name]).schema_arrow
        return schema.empty_table().select(columns).to_pandas()

    def _split(self, name: str) -> CameraSplit | None:
        """The table split by camera (made at the first camera read: one pass over the file
        instead of one per camera); None without a scratch folder."""
        path = self.files[name]
        split = self._splits.get(name)
        if split is not None and split.path == path:
            return split
        if split is not None:
            split.remove()
            del self._splits[name]
        if self.scratch is None or not self.scratch.is_dir():
            return None
        split = self._splits[name] = CameraSplit(path, self.scratch)
        return split

    def rows(self, name: str) -> int:
        """Number of rows of a table (file tables from their metadata)."""
        if name in self.memory:
            return len(self.memory[name])
        return pq.ParquetFile(self.files[name]).metadata.num_rows
