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

from simnet.logs import ColumnLog, TableSink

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
