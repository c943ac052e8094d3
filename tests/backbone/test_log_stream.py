"""A streamed log's Parquet file holds exactly the rows and types of the in-memory log.

Full chunks after the first are written through Arrow (strings decoded from their codes by
Arrow, no pandas frame); the first through pandas (it fixes the schema). Both paths must give
the table :meth:`ColumnLog.to_frame` gives.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from simnet import table_split
from simnet.logs import ColumnLog, TableSink, TableStore

COLUMNS = {"camera": object, "frame": np.int64, "time": np.float64, "score": np.float64}


def _fill(log: ColumnLog, rng: np.random.Generator) -> None:
    for frame in range(1, 40):
        n = int(rng.integers(0, 6))
        log.append(
            n,
            camera=f"cam{frame % 3}" if frame % 4 else [f"c{k}" for k in range(n)],
            frame=frame,
            time=frame / 10.0,
            score=rng.random(n),
        )


def test_streamed_file_equals_memory_log(tmp_path: Path) -> None:
    memory = ColumnLog(COLUMNS)
    streamed = ColumnLog(COLUMNS, TableSink(tmp_path / "t.parquet"), chunk_rows=7)
    _fill(memory, np.random.default_rng(0))
    _fill(streamed, np.random.default_rng(0))
    streamed.close()
    back = pd.read_parquet(tmp_path / "t.parquet")
    ref = memory.to_frame()
    assert len(ref) > 50 and pq.ParquetFile(tmp_path / "t.parquet").num_row_groups > 5
    assert back.dtypes.to_dict() == ref.dtypes.to_dict()
    pd.testing.assert_frame_equal(back, ref)
    assert back["camera"].map(type).eq(str).all()


def test_camera_reads_from_the_split_equal_filtering(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """One camera's rows read from the per-camera split (one pass over the file, several
    passes when the cameras outnumber the open writers) equal filtering the whole file."""
    log = ColumnLog(COLUMNS, TableSink(tmp_path / "t.parquet"), chunk_rows=7)
    _fill(log, np.random.default_rng(1))
    log.close()
    scratch = tmp_path / "spool"
    scratch.mkdir()
    monkeypatch.setattr(table_split, "WRITERS", 2)
    monkeypatch.setattr(table_split, "BATCH_ROWS", 5)
    split_store = TableStore({}, {"t": tmp_path / "t.parquet"}, scratch=scratch)
    plain_store = TableStore({}, {"t": tmp_path / "t.parquet"})
    cameras = sorted(set(pd.read_parquet(tmp_path / "t.parquet")["camera"]))
    assert len(cameras) > 3
    for cam in [*cameras, "absent"]:
        for columns in (None, ["frame", "score"], ["camera", "time"]):
            got = split_store.read("t", columns, camera=cam)
            ref = plain_store.read("t", columns, camera=cam)
            pd.testing.assert_frame_equal(got, ref)
    folder = split_store._splits["t"].folder
    assert folder.parent == scratch and len(list(folder.iterdir())) == len(cameras)
    split_store._splits["t"].remove()
    assert not folder.exists()
