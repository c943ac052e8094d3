"""The shared CSMA/CA channel: Bianchi's saturation throughput, hidden terminals, drops."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.network.bianchi import bianchi_tau, bianchi_throughput
from tests.network.helpers import harness

RATE = 1e6
# Bianchi (2000), Table II (FHSS): slot 50 µs, SIFS 28 µs, DIFS 128 µs, PHY header
# 128 bit, MAC header 272 bit, payload 8184 bit, ACK 112 bit + PHY header; W = 32, m = 3.
BIANCHI_MAC = {
    "kind": "shared",
    "rate_bps": RATE,
    "slot_s": 50e-6,
    "sifs_s": 28e-6,
    "difs_s": 128e-6,
    "cw_min": 31,
    "cw_max": 255,
    "retry_limit": 10_000,  # the model retries without limit
    "phy_header_s": 128e-6,
    "ack_bytes": 14,
}
PAYLOAD_BYTES, MAC_HEADER_BYTES = 1023, 34


def _saturated_throughput(n: int, sim_s: float, seed: int = 1) -> tuple[float, dict]:
    nodes = [f"n{i}" for i in range(n)]
    cfg = {
        "topology": {"kind": "full"},
        "link": {"latency": 0.0},
        "interface": {"header_bytes": MAC_HEADER_BYTES},
        "medium": BIANCHI_MAC,
        "delivery": {"ttl": None},
    }
    h = harness(cfg, nodes, seed=seed)
    frames = int(sim_s / 8.4e-3) + 20  # more than the channel can carry: always backlogged
    payload = bytes(PAYLOAD_BYTES)
    for i, node in enumerate(nodes):
        for _ in range(frames):
            h.net.send(node, payload, "gallery", nodes[(i + 1) % n])
    h.env.run(until=sim_s)
    delivered = int(np.isfinite(h.frame()["delivered_at"]).sum())
    return delivered * PAYLOAD_BYTES * 8 / (sim_s * RATE), h.net.mac


def test_bianchi_fixed_point_known_values() -> None:
    # one station never collides: tau = 2 / (W + 1)
    assert bianchi_tau(1, 32, 3) == (pytest.approx(2 / 33), 0.0)
    tau, p = bianchi_tau(10, 32, 3)
    assert p == pytest.approx(1 - (1 - tau) ** 9, rel=1e-12)
    series = sum((2 * p) ** k for k in range(3))
    assert tau == pytest.approx(2 / (1 + 32 + p * 32 * series), rel=1e-10)


@pytest.mark.parametrize("n", [2, 5, 10, 20])
def test_saturation_throughput_matches_bianchi(n: int) -> None:
    model = bianchi_throughput(
        n, 31, 255, 50e-6, 28e-6, 128e-6, (128 + 272) * 1e-6, 8184e-6, (128 + 112) * 1e-6
    )
    sim, mac = _saturated_throughput(n, sim_s=15.0)
    assert sim == pytest.approx(model.throughput, rel=0.10)
    # the simulated per-attempt collision probability is near the model's p too
    p_sim = mac["collisions"] / mac["attempts"]
    assert p_sim == pytest.approx(model.p, abs=0.05)


def _three_in_a_row(carrier_sense_m: float, gap_s: float) -> tuple:
    """a — b — c, 100 m apart; a broadcasts at 0, c at ``gap_s`` (frames last 8.2 ms)."""
    xs = {"a": 0.0, "b": 100.0, "c": 200.0}
    cfg = {
        "topology": {"kind": "edges", "edges": [["a", "b"], ["b", "c"]]},
        "link": {"latency": 0.0},
        "medium": {
            "kind": "shared",
            "rate_bps": RATE,
            "carrier_sense_m": carrier_sense_m,
            "interference_m": 150.0,
        },
    }
    h = harness(cfg, list(xs), positions=lambda n, _t: np.array([xs[n], 0.0, 0.0]))
    h.net.send("a", bytes(1000), "gallery")
    h.env.run(until=gap_s)
    h.net.send("c", bytes(1000), "gallery")
    h.env.run(until=1.0)
    return h.frame(), h


def test_hidden_terminals_collide_at_the_middle_node() -> None:
    frame, h = _three_in_a_row(carrier_sense_m=150.0, gap_s=0.002)
    assert list(frame["dropped_reason"]) == ["collision", "collision"]
    assert list(frame["dst"]) == ["b", "b"]
    assert frame["delivered_at"].isna().all()
    assert h.inbox["b"] == []
    s = h.net.summary()["medium"]
    assert s["collision_rate"]["b"] == 1.0 and s["collisions"] == 2


def test_senders_in_carrier_sense_range_defer_and_do_not_collide() -> None:
    frame, h = _three_in_a_row(carrier_sense_m=250.0, gap_s=0.002)
    assert list(frame["dropped_reason"]) == ["", ""]
    assert len(h.inbox["b"]) == 2
    airtime = 20e-6 + 1000 * 8 / RATE
    first, second = sorted(frame["delivered_at"])
    # c waited for a's frame, then DIFS, then its backoff (0..15 slots of 9 µs)
    assert first <= airtime + 34e-6 + 15 * 9e-6 + 1e-12
    assert second - first >= airtime + 34e-6 - 1e-12
    assert h.net.summary()["medium"]["collision_rate"]["b"] == 0.0


def test_unicast_through_hidden_terminal_is_retried_then_dropped() -> None:
    xs = {"a": 0.0, "b": 100.0, "c": 200.0}
    cfg = {
        "topology": {"kind": "edges", "edges": [["a", "b"], ["b", "c"]]},
        "link": {"latency": 0.0},
        "medium": {
            "kind": "shared",
            "rate_bps": RATE,
            "carrier_sense_m": 150.0,
            "interference_m": 150.0,
            "retry_limit": 2,
            "cw_max": 15,  # the backoff never outlasts a frame: every retry collides
        },
        "delivery": {"ttl": None},
    }
    h = harness(cfg, list(xs), positions=lambda n, _t: np.array([xs[n], 0.0, 0.0]))
    for _ in range(3):
        h.net.send("a", bytes(1000), "gallery", "b")
        h.net.send("c", bytes(1000), "gallery", "b")
    h.env.run(until=2.0)
    f = h.frame()
    assert (f["dropped_reason"] == "retry_limit").all() and len(f) == 6
    assert (f["attempts"] == 3).all()  # the first try and retry_limit retransmissions
    s = h.net.summary()
    assert s["medium"]["retry_limit"] == 6
    # bytes on air count every attempt
    assert s["bytes_on_air_total"] == 6 * 3 * 1000


def test_mac_queue_overflow_is_recorded_as_queue() -> None:
    cfg = {
        "topology": {"kind": "full"},
        "interface": {"buffer_messages": 1},
        "medium": {"kind": "shared", "rate_bps": RATE},
    }
    h = harness(cfg, ["a", "b"])
    for _ in range(4):  # one on the channel, one waiting, two dropped
        h.net.send("a", bytes(500), "gallery")
    h.env.run(until=1.0)
    f = h.frame()
    assert list(f["dropped_reason"]) == ["queue", "queue", "", ""]
    assert f["delivered_at"].notna().sum() == 2


def test_same_seed_same_channel() -> None:
    a, _ = _saturated_throughput(5, sim_s=1.0, seed=3)
    b, _ = _saturated_throughput(5, sim_s=1.0, seed=3)
    c, _ = _saturated_throughput(5, sim_s=1.0, seed=4)
    assert a == b and a != c


def test_unicast_to_a_crashed_node_is_not_acknowledged() -> None:
    cfg = {
        "topology": {"kind": "full"},
        "medium": {"kind": "shared", "rate_bps": RATE, "retry_limit": 3},
        "failures": {"nodes": [{"node": "b", "at": 0.0}]},
    }
    h = harness(cfg, ["a", "b"])
    h.net.send("a", bytes(200), "gallery", "b")
    h.env.run(until=1.0)
    f = h.frame()
    assert list(f["dropped_reason"]) == ["retry_limit"] and list(f["attempts"]) == [4]
    assert h.inbox["b"] == []
