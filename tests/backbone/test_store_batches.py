"""A TableStore's per-camera batches: every path gives the camera's rows in table order."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from simnet.logs import TableStore


def _table() -> pd.DataFrame:
    cams = ["b", "a", "c", "a", "b", "a"] * 7
    return pd.DataFrame(
        {"camera": cams, "frame": [i // 3 for i in range(len(cams))], "v": range(len(cams))}
    )


@pytest.mark.parametrize("where", ["memory", "split", "file"])
def test_batches_give_a_cameras_rows_in_order(tmp_path: Path, where: str) -> None:
    df = _table()
    path = tmp_path / "t.parquet"
    pq.write_table(pa.Table.from_pandas(df, preserve_index=False), path, row_group_size=5)
    if where == "memory":
        store = TableStore({"t": df}, {})
    else:
        scratch = tmp_path / "spool" if where == "split" else None
        if scratch is not None:
            scratch.mkdir()
        store = TableStore({}, {"t": path}, scratch)
    assert store.cameras("t") == ["a", "b", "c"]
    for cam in ("a", "b", "c"):
        parts = list(store.batches("t", ["frame", "v"], cam, rows=4))
        assert all(len(p) <= 4 for p in parts)
        got = pd.concat(parts, ignore_index=True)
        want = df[df.camera == cam][["frame", "v"]].reset_index(drop=True)
        pd.testing.assert_frame_equal(got, want, check_dtype=False)
    (empty,) = store.batches("t", ["frame", "v"], "nobody", rows=4)
    assert list(empty.columns) == ["frame", "v"] and len(empty) == 0
