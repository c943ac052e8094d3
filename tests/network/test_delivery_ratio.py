"""Honest delivery figures: every intended recipient counts; via / tx on relayed copies."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis.communication import delivery_ratios
from tests.network.helpers import harness


def test_broadcast_into_a_closed_window_counts_as_undelivered() -> None:
    cfg = {
        "topology": {"kind": "full"},
        "windows": [{"kind": "schedule", "open": [[0.0, 1.0]]}],
        "delivery": {"hold_while_down": False},
    }
    h = harness(cfg, ["a", "b", "c"])
    h.net.send("a", b"x" * 10, "gallery")  # window open: reaches b and c
    h.env.run(until=2.0)
    h.net.send("a", b"y" * 10, "gallery")  # window closed: reaches no one, leaves no row
    h.net.send("b", b"z" * 10, "control", "c")  # a unicast into the closed window
    h.env.run(until=3.0)
    s = h.net.summary()
    # the old figure only sees rows: the closed-window broadcast left none
    assert s["delivery_ratio_of_attempts"] == pytest.approx(2 / 3)
    assert s["delivery_ratio"] == pytest.approx(2 / 5)
    assert s["delivery_ratio_by_kind"] == {"control": 0.0, "gallery": pytest.approx(2 / 4)}
    intended = h.net.intended_frame()
    assert list(intended["recipients"]) == [2, 2, 1]
    assert list(intended["dst"]) == ["", "", "c"]


def test_broadcast_to_nobody_counts_once() -> None:
    xs = {"a": 0.0, "b": 10.0, "far": 500.0}
    cfg = {"topology": {"kind": "range", "range_m": 50.0}}
    h = harness(cfg, list(xs), positions=lambda n, _t: np.array([xs[n], 0.0, 0.0]))
    h.net.send("far", b"q", "gallery")  # no neighbour at all
    h.net.send("a", b"p", "gallery")  # reaches b
    h.env.run(until=1.0)
    s = h.net.summary()
    assert list(h.net.intended_frame()["recipients"]) == [1, 1]
    assert s["delivery_ratio"] == pytest.approx(1 / 2)


def test_via_and_tx_on_a_two_hop_path() -> None:
    cfg = {
        "topology": {"kind": "line"},
        "link": {"latency": 0.01},
        "forwarding": {"kind": "flood", "hop_limit": 2},
    }
    h = harness(cfg, ["a", "b", "c"])
    h.net.send("a", b"g" * 20, "gallery")
    h.env.run(until=1.0)
    f = h.frame().sort_values(["hops", "dst"]).reset_index(drop=True)
    assert list(zip(f["via"], f["dst"], f["hops"], strict=True)) == [
        ("a", "b", 1),
        ("b", "a", 2),  # b's rebroadcast is heard by a again (a duplicate)
        ("b", "c", 2),
    ]
    assert (f["src"] == "a").all() and f["id"].nunique() == 1
    assert f.loc[1, "tx"] == f.loc[2, "tx"] != f.loc[0, "tx"]  # one rebroadcast, two rows
    assert f.loc[2, "delivered_at"] == pytest.approx(0.02)
    s = h.net.summary()
    assert s["transmissions"] == 2
    assert s["delivery_ratio"] == 1.0  # flooding: meant for b and c, both got it
    assert list(h.net.intended_frame()["recipients"]) == [2]


def test_via_and_attempts_on_a_two_hop_path_over_the_shared_channel() -> None:
    cfg = {
        "topology": {"kind": "line"},
        "link": {"latency": 0.0},
        "forwarding": {"kind": "flood", "hop_limit": 2},
        "medium": {"kind": "shared", "rate_bps": 1e6},
    }
    h = harness(cfg, ["a", "b", "c"])
    h.net.send("a", b"u" * 100, "detections", "c")  # c is not a's neighbour: flooded towards it
    h.env.run(until=1.0)
    f = h.frame()
    row = f[f["dst"] == "c"].iloc[0]
    assert row["via"] == "b" and row["hops"] == 2 and row["attempts"] == 1
    assert not math.isnan(row["delivered_at"])
    assert h.net.summary()["delivery_ratio_by_kind"] == {"detections": 1.0}


def test_delivery_ratios_caps_a_broadcast_at_its_recipients() -> None:
    messages = pd.DataFrame(
        {
            "id": [1, 1, 1, 2],
            "src": ["a", "a", "a", "a"],
            "dst": ["b", "c", "d", "b"],
            "kind": ["gallery", "gallery", "gallery", "control"],
            "sent_at": [0.0, 0.0, 0.0, 0.0],
            "delivered_at": [1.0, 1.0, 1.0, float("nan")],
        }
    )
    intended = pd.DataFrame(
        {
            "id": [1, 2, 3],
            "src": ["a", "a", "a"],
            "dst": ["", "b", ""],
            "kind": ["gallery", "control", "gallery"],
            "recipients": [2, 1, 3],  # message 1 reached a node that joined after sending
        }
    )
    r = delivery_ratios(messages, intended)
    assert r["delivery_ratio"] == pytest.approx(2 / 6)
    assert r["delivery_ratio_by_kind"] == {"control": 0.0, "gallery": pytest.approx(2 / 5)}
    assert r["delivery_ratio_of_attempts"] == pytest.approx(3 / 4)
