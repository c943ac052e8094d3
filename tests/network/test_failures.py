"""Node crashes and recoveries, link failures, partitions, random crashes."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from tests.network.helpers import harness

NODES = ["a", "b", "c", "d"]


def _senders(h, period: float = 0.5, until: float = 30.0) -> None:  # type: ignore[no-untyped-def]
    """Every node broadcasts every ``period`` s (only while the engine thinks it is up)."""
    for i, n in enumerate(NODES):

        def send(n: str = n) -> None:
            if h.net.up[n]:
                h.net.send(n, b"gallery", "gallery")

        h.every(period, send, start=0.01 * (i + 1), until=until)


def test_crash_and_recovery_rows_stop_and_resume() -> None:
    cfg = {"failures": {"nodes": [{"node": "b", "at": 10.0, "until": 20.0}]}}
    h = harness(cfg, NODES)
    _senders(h)
    h.env.run(31)
    assert h.states == [(10.0, "b", False), (20.0, "b", True)]
    df = h.frame()
    down = (df["sent_at"] >= 10) & (df["sent_at"] < 20)
    assert not (down & (df["src"] == "b")).any()  # b sends nothing while down
    assert (df["src"] == "b").any() and ((df["src"] == "b") & (df["sent_at"] >= 20)).any()
    to_b = df["dst"] == "b"
    assert (df.loc[to_b & down, "dropped_reason"] == "node_down").all()
    assert df.loc[to_b & ~down, "delivered_at"].notna().all()
    got = np.array([d.delivered_at for d in h.inbox["b"]])
    assert not ((got >= 10) & (got < 20)).any() and (got >= 20).any()


def test_crash_drops_the_queue_as_node_down() -> None:
    cfg = {
        "topology": {"kind": "line"},
        "link": {"rate_bps": 8000.0},
        "failures": {"nodes": [{"node": "a", "at": 1.5}]},
    }
    h = harness(cfg, ["a", "b"])
    for _ in range(5):
        h.net.send("a", bytes(1000), "gallery", "b")  # 1 s each
    h.env.run(10)
    reasons = h.frame().sort_values("id")["dropped_reason"].tolist()
    # msg 1 arrived at 1.01, msg 2 was on air at 1.5 and still arrives, 3-5 were queued
    assert reasons == ["", "", "node_down", "node_down", "node_down"]
    assert h.net.send("a", b"x", "control") == 6 and h.net.stats["sends_while_down"] == 1


def test_partition_cuts_links_between_groups_only() -> None:
    cfg = {"failures": {"partitions": [{"at": 5.0, "until": 15.0, "groups": [["a", "b"]]}]}}
    h = harness(cfg, NODES)
    _senders(h, until=20.0)
    h.env.run(21)
    df = h.frame()
    group = {"a": 0, "b": 0, "c": 1, "d": 1}
    cross = df["src"].map(group) != df["dst"].map(group)
    during = (df["sent_at"] >= 5) & (df["sent_at"] < 15)
    assert not (cross & during).any()  # no attempts at all: they are not neighbours
    assert df.loc[~cross | ~during, "delivered_at"].notna().all()
    assert (cross & ~during).any()


def test_link_failure_one_direction() -> None:
    cfg = {"failures": {"links": [{"a": "a", "b": "b", "at": 2.0, "until": 4.0, "directed": True}]}}
    h = harness(cfg, ["a", "b"])
    log = []
    h.every(1.0, lambda: log.append((h.net.neighbours("a"), h.net.neighbours("b"))), start=0.5)
    h.env.run(6)
    assert log == [(["b"], ["a"])] * 2 + [([], ["a"])] * 2 + [(["b"], ["a"])] * 2


def test_random_crashes_finish_and_alternate() -> None:
    cfg = {
        "failures": {"random": [{"mtbf": 5.0, "mttr": 2.0}], "keep_state_on_recovery": True},
        "forwarding": {"kind": "flood", "hop_limit": 3},
        "topology": {"kind": "ring"},
    }
    h = harness(cfg, NODES, seed=11)
    _senders(h, period=0.2, until=200.0)
    h.env.run(200)
    assert len(h.states) > 40
    for n in NODES:
        ups = [up for _, node, up in h.states if node == n]
        assert ups == [False, True] * (len(ups) // 2) + [False] * (len(ups) % 2)
    downtime = {n: 0.0 for n in NODES}
    for n in NODES:
        ev = [(t, up) for t, node, up in h.states if node == n] + [(200.0, True)]
        downtime[n] = sum(t1 - t0 for (t0, u0), (t1, _) in itertools.pairwise(ev) if not u0)
    frac = np.mean(list(downtime.values())) / 200.0
    assert frac == pytest.approx(2.0 / 7.0, abs=0.12)  # mttr / (mtbf + mttr)
    assert len(h.frame()) > 1000
