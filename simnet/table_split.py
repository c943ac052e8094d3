"""A streamed table's rows split by camera into one Parquet file per camera, in one pass.

The metrics and the MOT files read a run's tables one camera at a time. Filtering the whole
file for each camera reads it once per camera (C cameras: C passes over every row); the
split reads it once per group of :data:`WRITERS` cameras, sorts each batch's rows by camera
(stably, so every camera keeps its rows in table order) and appends each camera's slice to
its own file (LZ4: these files live only until the run's outputs are written). Memory: one
batch and the open writers' buffers, whatever the table's length. 8 cameras, 40 s of
`campus8`: reading every camera's truth and track rows 1.9 s filtering, 1.25 s split
(split included); the gain grows with the number of cameras.
"""

from __future__ import annotations

import shutil
import tempfile
import weakref
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

WRITERS = 128
"""Most per-camera files open at once (one pass over the table per group of cameras)."""

BATCH_ROWS = 1 << 16
"""Rows read from the table at a time."""


class CameraSplit:
    """Each camera's rows of the Parquet table ``path`` in its own file, under a temporary
    folder in ``scratch`` (removed with this object, or with ``scratch``).

    Parameters
    ----------
    path : Path
        A Parquet file with a string ``camera`` column.
    scratch : Path
        An existing folder for the per-camera files (a run's spool folder).
    """

    def __init__(self, path: Path, scratch: Path) -> None:
        self.path = Path(path)
        source = pq.ParquetFile(self.path)
        self.schema = source.schema_arrow
        prefix = f".{self.path.stem}.by-camera-"
        self.folder = Path(tempfile.mkdtemp(prefix=prefix, dir=scratch))
        self._cleanup = weakref.finalize(self, shutil.rmtree, self.folder, True)
        cameras = parquet_cameras(source)
        self.files = {c: self.folder / f"{i}.parquet" for i, c in enumerate(cameras)}
        for start in range(0, len(cameras), WRITERS):
            self._write_group(source, cameras[start : start + WRITERS])

    def _write_group(self, source: pq.ParquetFile, group: list[str]) -> None:
        strings = [f.name for f in self.schema if pa.types.is_string(f.type)]
        writers = {
            c: pq.ParquetWriter(
                self.files[c], self.schema, compression="lz4", use_dictionary=strings
            )
            for c in group
        }
        lookup = {c: k for k, c in enumerate(group)}
        try:
            for batch in row_group_batches(source, BATCH_ROWS):
                encoded = pc.dictionary_encode(batch.column("camera"))
                names = encoded.dictionary.to_pylist()
                to_group = np.array([lookup.get(n, -1) for n in names], np.int64)
                codes = to_group[encoded.indices.to_numpy(zero_copy_only=False)]
                order = np.argsort(codes, kind="stable")
                bounds = np.searchsorted(codes[order], np.arange(len(group) + 1))
                rows = batch.take(pa.array(order))
                for k, c in enumerate(group):
                    if bounds[k + 1] > bounds[k]:
                        part = rows.slice(int(bounds[k]), int(bounds[k + 1] - bounds[k]))
                        writers[c].write_table(pa.Table.from_batches([part], self.schema))
        finally:
            for w in writers.values():
                w.close()

    def read(self, camera: str, columns: list[str]) -> pa.Table:
        """``columns`` of ``camera``'s rows, in table order (none: an empty table)."""
        path = self.files.get(camera)
        if path is None:
            return self.schema.empty_table().select(columns)
        return pq.ParquetFile(path).read(columns=columns)

    def batches(self, camera: str, columns: list[str], rows: int) -> Iterator[pa.RecordBatch]:
        """``columns`` of ``camera``'s rows in table order, ``rows`` at a time (none: no
        batch)."""
        path = self.files.get(camera)
        if path is not None:
            yield from row_group_batches(pq.ParquetFile(path), rows, columns)

    def remove(self) -> None:
        """Delete the per-camera files now."""
        self._cleanup()


def parquet_cameras(source: pq.ParquetFile) -> list[str]:
    """The distinct values of the ``camera`` column, sorted."""
    seen: set[str] = set()
    for batch in row_group_batches(source, BATCH_ROWS, ["camera"]):
        seen.update(pc.unique(batch.column("camera")).to_pylist())
    return sorted(seen)


def row_group_batches(
    source: pq.ParquetFile, rows: int, columns: list[str] | None = None
) -> Iterator[pa.RecordBatch]:
    """A Parquet file's rows in order, ``rows`` at a time, one row group after the other.

    ``iter_batches`` over the whole file reads ahead across row groups, so its memory grows
    with the file (campus8, ``truth``: +46 MB peak at 5 row groups, +84 MB at 16); a row
    group at a time it stays flat (+44 / +50 MB).
    """
    for group in range(source.num_row_groups):
        yield from source.iter_batches(batch_size=rows, row_groups=[group], columns=columns)
