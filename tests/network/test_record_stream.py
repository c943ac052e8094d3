"""The ``messages`` table streamed while the run goes equals the table kept in memory.

Rows are recorded when a copy goes on air, so with queues, relays and retries they are
added out of send-time order; the streamed file must still be the whole table sorted by
``(sent_at, id, dst)`` (stable in add order), written in several row groups from a small
window, and reading it back in add order must give the in-memory table.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from simnet import logs
from simnet.network import record_stream, records
from simnet.network.records import RecordTable, RowColumn
from tests.network.helpers import harness

NODES = [f"n{i}" for i in range(6)]
FLOOD = {  # slow links and a shared interface: queues build up, relays come late
    "topology": {"kind": "ring"},
    "link": {
        "latency": 0.002,
        "rate_bps": 1e6,
        "jitter": {"kind": "uniform", "max": 0.004},
        "loss": {"kind": "bernoulli", "p": 0.2},
    },
    "interface": {"kind": "shared", "buffer_messages": 6},
    "forwarding": {"kind": "flood", "hop_limit": 3},
    "delivery": {"ttl": 0.5},
    "max_bytes": 6000,  # of a payload
}
CSMA = {  # unicasts with collisions and retries (the ``attempts`` column)
    "topology": {"kind": "full"},
    "link": {"latency": 0.0},
    "medium": {"kind": "shared", "rate_bps": 1e6, "retry_limit": 3},
    "max_bytes": 1500,
}


def _run(cfg: dict[str, Any], spool: Path | None, seed: int = 5) -> Any:
    """Random sends from every node for 10 s; the network afterwards."""
    h = harness({k: v for k, v in cfg.items() if k != "max_bytes"}, NODES, seed=seed)
    if spool is not None:
        h.net.stream_records(spool)
    rng = np.random.default_rng(seed)
    for k, node in enumerate(NODES):
        times = np.sort(rng.uniform(0.0, 10.0, 80))
        sizes = rng.integers(200, cfg["max_bytes"], 80)
        dsts = rng.integers(-1, len(NODES), 80)

        def proc(node: str = node, times: np.ndarray = times, sizes=sizes, dsts=dsts):  # type: ignore[no-untyped-def]
            for t, size, d in zip(times.tolist(), sizes.tolist(), dsts.tolist(), strict=True):
                if t > h.env.now:
                    yield h.env.timeout(t - h.env.now)
                dst = None if d < 0 or NODES[d] == node else NODES[d]
                h.net.send(node, bytes(size), "gallery", dst)

        h.env.process(proc())
        del k
    h.env.run(until=11.0)
    h.net.finish()
    h.net.close_records()
    return h.net


def _sorted(frame: pd.DataFrame) -> pd.DataFrame:
    """What the engine writes for an in-memory table: documented order, by send time."""
    extra = [c for c in ("attempts",) if c in frame.columns]
    table = frame[[*logs.MESSAGE_COLUMNS, *extra]]
    return table.sort_values(["sent_at", "id", "dst"], kind="stable").reset_index(drop=True)


@pytest.mark.parametrize("cfg", [FLOOD, CSMA], ids=["flood", "csma"])
def test_streamed_messages_equal_the_in_memory_table(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, cfg: dict[str, Any]
) -> None:
    monkeypatch.setattr(records, "WINDOW_ROWS", 16)
    monkeypatch.setattr(logs, "CHUNK_ROWS", 37)
    monkeypatch.setattr(record_stream, "INTENDED_BLOCK", 7)
    windows: list[int] = []
    write_out = RecordTable._write_out

    def spy(self: RecordTable, horizon: float) -> None:
        windows.append(len(self.dst))
        write_out(self, horizon)

    monkeypatch.setattr(RecordTable, "_write_out", spy)
    memory_net = _run(cfg, None)
    memory = memory_net.records_frame()
    streamed_net = _run(cfg, tmp_path)
    path = tmp_path / "messages.parquet"
    back = pd.read_parquet(path)
    # the rows really were recorded out of send-time order
    assert (np.diff(memory["sent_at"].to_numpy()) < 0).sum() > 5
    assert len(memory) > 400
    pd.testing.assert_frame_equal(back, _sorted(memory))
    assert pq.ParquetFile(path).num_row_groups >= len(memory) // 37
    # bounded window: rows left memory while the run went, not only at the end
    assert len(windows) > 10 and max(windows[:-1]) < len(memory) / 4
    pd.testing.assert_frame_equal(streamed_net.records_frame(), memory)
    intended = memory_net.intended_frame()
    assert len(intended) == 6 * 80 and (intended["dst"] == "").any()
    pd.testing.assert_frame_equal(streamed_net.intended_frame(), intended)
    assert streamed_net.summary() == memory_net.summary()
    if cfg is CSMA:
        assert (back["attempts"] > 1).any() and (back["dropped_reason"] == "collision").any()


def test_row_column_refuses_rows_written_out() -> None:
    col = RowColumn()
    col.extend([10, 11, 12, 13])
    col.drop_head(2)
    assert col[2] == 12 and col[3] == 13 and len(col) == 2
    col[3] = 99
    assert list(col) == [12, 99]
    for bad in (1, 0, -1):
        with pytest.raises(IndexError):
            col[bad]
        with pytest.raises(IndexError):
            col[bad] = 0


def test_stream_refuses_a_row_older_than_what_it_wrote(tmp_path: Path) -> None:
    stream = record_stream.RecordStream(tmp_path)
    table = RecordTable()
    for k, sent in enumerate([0.5, 0.1, 0.7]):
        table.add((k + 1, "a", "gallery", 10, 1, sent, "a"), "b", k)
    frame = table.to_frame().assign(row=np.arange(3))
    stream.write(frame.iloc[:2])  # sorted within the block: 0.1 then 0.5
    stream.write(frame.iloc[2:])
    with pytest.raises(RuntimeError, match="recorded after"):
        stream.write(frame.iloc[:1])  # sent at 0.5 s, after 0.7 s was written
    stream.close()
    back = pd.read_parquet(tmp_path / "messages.parquet")
    assert back["sent_at"].tolist() == [0.1, 0.5, 0.7] and back["id"].tolist() == [2, 1, 3]
