"""Communication windows and ONE contact traces."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from simnet.network.trace import read_one_trace
from tests.network.helpers import harness


def _is_open(t: np.ndarray, period: float, open_s: float, offset: float) -> np.ndarray:
    return ((t - offset) % period) < open_s


def test_periodic_window_delivers_nothing_while_closed() -> None:
    period, open_s, offset = 10.0, 3.0, 2.0
    cfg = {
        "topology": {"kind": "line"},
        "link": {"latency": 0.05},
        "windows": [{"kind": "periodic", "period": period, "open": open_s, "offset": offset}],
        "delivery": {"hold_while_down": False},
    }
    h = harness(cfg, ["a", "b"])
    h.every(0.1, lambda: h.net.send("a", b"x", "control", "b"), start=0.01, until=60.0)
    h.env.run(61)
    df = h.frame()
    sent = df["sent_at"].to_numpy()
    delivered = df["delivered_at"].notna().to_numpy()
    opened = _is_open(sent, period, open_s, offset)
    arrive_open = _is_open(sent + 0.05, period, open_s, offset)
    assert not delivered[~opened].any()
    assert (df.loc[~opened, "dropped_reason"] == "link_down").all()
    # sent while open and arriving before the close: delivered; in flight at close: lost
    assert delivered[opened & arrive_open].all()
    assert not delivered[opened & ~arrive_open].any()
    assert delivered.sum() == pytest.approx(6 * 29, abs=6)  # 6 windows x ~29 sends


def test_link_window_and_schedule_hold_until_open() -> None:
    cfg = {
        "topology": {"kind": "full"},
        "link": {"latency": 0.01},
        "windows": [
            {"kind": "schedule", "open": [[5.0, 6.0], [20.0, 30.0]], "links": [["a", "b"]]}
        ],
        "delivery": {"ttl": 8.0},
    }
    h = harness(cfg, ["a", "b", "c"])
    for t in (1.0, 10.0):
        h.env.timeout(t).callbacks.append(lambda _e: h.net.send("a", b"x", "control", "b"))
    h.env.timeout(1.0).callbacks.append(lambda _e: h.net.send("a", b"x", "control", "c"))
    h.env.run(40)
    # a->c is not windowed; a->b waits for the window at 5 s; the second one's TTL (18 s)
    # passes before the window at 20 s
    assert [d.delivered_at for d in h.inbox["c"]] == pytest.approx([1.01])
    assert [d.delivered_at for d in h.inbox["b"]] == pytest.approx([5.01])
    df = h.frame().set_index("id")
    assert df.loc[3, "dropped_reason"] == "ttl"
    assert h.net.neighbours("a") == ["c"]


TRACE = """\
# time CONN a b state
0 CONN a b up
2.5 CONN b c up
4 CONN a b down
6.0 CONN a b up
7 CONN b c down
"""


def test_one_trace_reproduces_link_state_exactly(tmp_path: Path) -> None:
    path = tmp_path / "contacts.txt"
    path.write_text(TRACE)
    cfg = {
        "topology": {"kind": "trace", "path": "contacts.txt"},
        "link": {"latency": 0.001},
        "delivery": {"hold_while_down": False},
    }
    h = harness(cfg, ["a", "b", "c"], base_dir=tmp_path)
    seen: list[tuple[float, list[str]]] = []
    h.every(0.5, lambda: seen.append((h.env.now, sorted(h.net.neighbours("b")))), until=9.0)
    h.every(0.5, lambda: h.net.send("a", b"x", "control", "b"), start=0.25, until=9.0)
    h.env.run(10)

    def expected(t: float) -> list[str]:
        out = []
        if t < 4 or t >= 6:
            out.append("a")
        if 2.5 <= t < 7:
            out.append("c")
        return out

    assert seen == [(t, expected(t)) for t, _ in seen]
    df = h.frame()
    up = (df["sent_at"] < 4) | (df["sent_at"] >= 6)
    assert df.loc[up, "delivered_at"].notna().all()
    assert (df.loc[~up, "dropped_reason"] == "link_down").all()


def test_trace_by_index(tmp_path: Path) -> None:
    path = tmp_path / "t.txt"
    path.write_text("1 CONN 1 3 up\n2 CONN 3 1 down\n")
    events = read_one_trace(path, ["x", "y", "z"], ids="index", index_base=1)
    assert [(e.time, e.a, e.b, e.up) for e in events] == [(1.0, 0, 2, True), (2.0, 2, 0, False)]


@pytest.mark.parametrize(("policy", "delivered"), [("lost", False), ("delivered", True)])
def test_message_in_flight_when_link_goes_down(policy: str, delivered: bool) -> None:
    cfg = {
        "topology": {"kind": "line"},
        "link": {"latency": 1.0},
        "windows": [{"kind": "schedule", "open": [[0.0, 0.5]]}],
        "delivery": {"in_flight": policy},
    }
    h = harness(cfg, ["a", "b"])
    h.net.send("a", b"x", "control", "b")  # arrives at 1.0, the window closed at 0.5
    h.env.run(2)
    row = h.frame().iloc[0]
    assert bool(h.inbox["b"]) is delivered
    assert row["dropped_reason"] == ("" if delivered else "link_down")
    assert row["tx"] == 0  # it did go on air


def test_finish_records_messages_still_queued() -> None:
    cfg = {"topology": {"kind": "line"}, "link": {"rate_bps": 800.0}}
    h = harness(cfg, ["a", "b"])
    for _ in range(3):
        h.net.send("a", bytes(100), "gallery")  # 1 s of airtime each
    h.env.run(1.5)
    assert len(h.frame()) == 2  # on air: messages 1 and 2; message 3 waits
    h.net.finish()
    df = h.frame().sort_values("id")
    assert df["id"].tolist() == [1, 2, 3]
    assert df["tx"].tolist() == [0, 1, -1]
    assert df["dropped_reason"].tolist() == ["", "", ""]
    summary = h.net.summary()
    assert summary["transmissions"] == 2 and summary["attempts"] == 3
    assert summary["bytes_on_air_total"] == 200
