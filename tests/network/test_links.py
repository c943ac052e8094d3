"""Delay, serialization, queueing, buffers and jitter of one link direction."""

from __future__ import annotations

import numpy as np
import pytest

from tests.network.helpers import harness

LATENCY = 0.025
RATE = 64_000.0  # bit/s
HEADER = 28


def _two(extra: dict | None = None, iface: dict | None = None):  # type: ignore[no-untyped-def]
    cfg = {
        "topology": {"kind": "line"},
        "link": {"latency": LATENCY, "rate_bps": RATE, **(extra or {})},
        "interface": {"header_bytes": HEADER, **(iface or {})},
    }
    return harness(cfg, ["a", "b"])


def test_single_message_delay_is_propagation_plus_serialization() -> None:
    h = _two()
    h.env.timeout(1.5).callbacks.append(lambda _e: h.net.send("a", bytes(972), "gallery", "b"))
    h.env.run(10)
    (d,) = h.inbox["b"]
    expected = LATENCY + (972 + HEADER) * 8 / RATE  # 0.025 + 0.125
    assert d.delivered_at - d.sent_at == pytest.approx(expected, abs=1e-12)
    row = h.frame().iloc[0]
    assert row["bytes"] == 972 + HEADER
    assert row["hops"] == 1 and row["dropped_reason"] == ""


def test_burst_kth_message_leaves_after_k_serializations() -> None:
    h = _two()
    n, size = 6, 472  # 500 bytes on air -> 62.5 ms each
    for _ in range(n):
        h.net.send("a", bytes(size), "gallery", "b")
    h.env.run(10)
    ser = (size + HEADER) * 8 / RATE
    got = [d.delivered_at for d in h.inbox["b"]]
    assert got == pytest.approx([LATENCY + k * ser for k in range(1, n + 1)], abs=1e-12)


def test_queue_drains_then_idle_interface_sends_at_once() -> None:
    h = _two()
    for _ in range(3):
        h.net.send("a", bytes(472), "gallery", "b")
    h.env.timeout(5.0).callbacks.append(lambda _e: h.net.send("a", bytes(472), "gallery", "b"))
    h.env.run(10)
    ser = 500 * 8 / RATE
    assert h.inbox["b"][-1].delivered_at == pytest.approx(5.0 + ser + LATENCY, abs=1e-12)


@pytest.mark.parametrize(("policy", "kept"), [("drop_tail", [1, 2, 3]), ("drop_oldest", [1, 4, 5])])
def test_full_buffer_drops_by_policy(policy: str, kept: list[int]) -> None:
    # message 1 is on air at once; the buffer holds 2 waiting messages
    h = _two(iface={"buffer_messages": 2, "policy": policy})
    ids = [h.net.send("a", bytes(472), "gallery", "b") for _ in range(5)]
    h.env.run(10)
    assert [d.msg_id for d in h.inbox["b"]] == kept
    df = h.frame().set_index("id")
    dropped = sorted(set(ids) - set(kept))
    assert (df.loc[dropped, "dropped_reason"] == "buffer").all()
    assert (df.loc[dropped, "tx"] == -1).all()
    ser = 500 * 8 / RATE
    # the survivors go back to back: no gap for the dropped ones
    assert [d.delivered_at for d in h.inbox["b"]] == pytest.approx(
        [LATENCY + k * ser for k in (1, 2, 3)], abs=1e-12
    )


def test_byte_buffer_counts_waiting_bytes() -> None:
    h = _two(iface={"buffer_bytes": 1200})  # two waiting 500-byte messages fit, not three
    for _ in range(5):
        h.net.send("a", bytes(472), "gallery", "b")
    h.env.run(10)
    reasons = h.frame().sort_values("id")["dropped_reason"].tolist()
    assert reasons == ["", "", "", "buffer", "buffer"]


def test_infinite_rate_gives_pure_latency() -> None:
    h = harness({"topology": {"kind": "line"}, "link": {"latency": 0.2}}, ["a", "b"])
    h.net.send("a", bytes(10_000), "gallery", "b")
    h.env.run(1)
    assert h.inbox["b"][0].delivered_at == pytest.approx(0.2, abs=1e-12)


@pytest.mark.parametrize(
    "jitter",
    [
        {"kind": "uniform", "max": 0.05},
        {"kind": "normal", "std": 0.05},
        {"kind": "exponential", "mean": 0.05},
    ],
)
def test_jitter_never_negative_and_fifo_unless_reordering(jitter: dict) -> None:
    for reorder in (False, True):
        h = _two({"latency": 0.01, "rate_bps": None, "jitter": jitter, "reorder": reorder})
        h.every(0.001, lambda h=h: h.net.send("a", bytes(10), "gallery", "b"), until=2.0)
        h.env.run(3)
        d = h.inbox["b"]
        delay = np.array([x.delivered_at - x.sent_at for x in d])
        ids = [x.msg_id for x in d]
        assert len(d) == 2000
        assert (delay >= 0).all()
        if reorder:
            assert ids != sorted(ids)  # jitter of 50 ms at 1 kHz must reorder
        else:
            assert ids == sorted(ids)
        if jitter["kind"] == "uniform" and reorder:
            assert delay.min() >= 0.01 and delay.max() <= 0.06
            assert delay.mean() == pytest.approx(0.035, abs=0.002)


def test_asymmetric_link_parameters() -> None:
    cfg = {
        "topology": {"kind": "line"},
        "link": {"latency": 0.01},
        "links": [{"src": "a", "dst": "b", "symmetric": False, "latency": 0.3}],
    }
    h = harness(cfg, ["a", "b"])
    h.net.send("a", b"x", "control", "b")
    h.net.send("b", b"x", "control", "a")
    h.env.run(1)
    assert h.inbox["b"][0].delivered_at == pytest.approx(0.3)
    assert h.inbox["a"][0].delivered_at == pytest.approx(0.01)


def test_normal_jitter_is_truncated_at_the_latency() -> None:
    h = _two(
        {
            "latency": 0.01,
            "rate_bps": None,
            "jitter": {"kind": "normal", "std": 0.02},
            "reorder": True,
        }
    )
    h.every(0.001, lambda: h.net.send("a", bytes(10), "gallery", "b"), until=4.0)
    h.env.run(5)
    delay = np.array([x.delivered_at - x.sent_at for x in h.inbox["b"]])
    assert len(delay) == 4000
    assert delay.min() >= 0.01 - 1e-12  # never before the latency
    # half-normal extra delay: mean std·sqrt(2/pi), here ±4 standard errors
    assert delay.mean() - 0.01 == pytest.approx(0.02 * np.sqrt(2 / np.pi), abs=4 * 0.0121 / 63)
