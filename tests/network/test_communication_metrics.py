"""analysis.communication on hand-built messages tables, and a same-seed check."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from analysis.communication import age_of_information, communication_metrics
from tests.network.helpers import harness

NAN = float("nan")
COLS = [
    "id",
    "src",
    "dst",
    "kind",
    "bytes",
    "hops",
    "sent_at",
    "delivered_at",
    "dropped_reason",
    "via",
    "tx",
]


def _table(rows: list[tuple]) -> pd.DataFrame:
    return pd.DataFrame(rows, columns=COLS)


def test_bytes_delivery_latency_on_a_hand_built_table() -> None:
    df = _table(
        [
            # broadcast 1 from a heard by b (0.1 s) and c (lost): one transmission of 100 B
            (1, "a", "b", "gallery", 100, 1, 0.0, 0.1, "", "a", 0),
            (1, "a", "c", "gallery", 100, 1, 0.0, NAN, "loss", "a", 0),
            # b relays it to c (0.3 s after a sent it) and back to a (duplicate to origin)
            (1, "a", "c", "gallery", 100, 2, 0.0, 0.3, "", "b", 1),
            (1, "a", "a", "gallery", 100, 2, 0.0, 0.3, "", "b", 1),
            # unicast 2 c -> a, 50 B, dropped from the buffer (never on air)
            (2, "c", "a", "control", 50, 1, 1.0, NAN, "buffer", "c", -1),
            # unicast 3 c -> a, 50 B, 0.5 s
            (3, "c", "a", "control", 50, 1, 2.0, 2.5, "", "c", 2),
        ]
    )
    m = communication_metrics(df, ["a", "b", "c"], duration_s=10.0)
    assert m["bytes_on_air_total"] == 250
    assert m["bytes_on_air_per_node_per_s"] == {"a": 10.0, "b": 10.0, "c": 5.0}
    assert m["transmissions"] == 3 and m["attempts"] == 6
    assert m["links"]["a->c"] == {"bytes": 100, "attempts": 1, "delivered": 0}
    assert m["links"]["b->a"] == {"bytes": 100, "attempts": 1, "delivered": 1}
    assert m["links"]["c->a"] == {"bytes": 50, "attempts": 2, "delivered": 1}
    # pairs: (1,b) ok, (1,c) ok via relay, (2,a) dropped, (3,a) ok; (1,a) is the origin
    assert m["delivery_ratio"] == pytest.approx(3 / 4)
    assert m["dropped"] == {"loss": 1, "buffer": 1, "link_down": 0, "ttl": 0, "node_down": 0}
    lat = np.array([0.1, 0.3, 0.5])
    assert m["latency_s"]["mean"] == pytest.approx(lat.mean())
    assert m["latency_s"]["p50"] == pytest.approx(0.3)
    assert m["latency_s"]["p95"] == pytest.approx(np.percentile(lat, 95))
    json.dumps(m, allow_nan=False)


def test_age_of_information_sawtooth() -> None:
    # b receives a's galleries sent at 0, 2, 4 with 1 s delay; observed from t=1 to 10:
    # age ramps 1->3 (1..3), 1->3 (3..5), 1->6 (5..10)
    df = _table(
        [(k + 1, "a", "b", "gallery", 10, 1, 2.0 * k, 2.0 * k + 1, "", "a", k) for k in range(3)]
        + [(9, "a", "b", "gallery", 10, 1, 1.0, 9.5, "", "a", 9)]  # stale copy: no effect
    )
    aoi = age_of_information(df, ["a", "b"], 10.0)
    area = 2 * (2 * 2) + (1 + 6) / 2 * 5  # 8 + 17.5
    assert aoi["mean"] == pytest.approx(area / 9.0)
    # fraction of time with age <= x: (2·clip(x-1, 0, 2) + clip(x-1, 0, 5)) / 9 = 0.95
    # is reached on the last ramp: (4 + x - 1) / 9 = 0.95 -> x = 5.55
    assert aoi["p95"] == pytest.approx(5.55, abs=1e-9)
    assert aoi["pairs"] == 1 and aoi["pairs_without_gallery"] == 1


def test_same_seed_same_table_different_seed_differs() -> None:
    cfg = {
        "topology": {"kind": "random_geometric", "radius": 0.6},
        "link": {
            "latency": 0.01,
            "rate_bps": 1e5,
            "jitter": {"kind": "exponential", "mean": 0.002},
            "loss": {"kind": "gilbert_elliott_time", "mean_good": 2, "mean_bad": 0.5},
        },
        "forwarding": {"kind": "gossip", "hop_limit": 3, "fanout": 2},
        "failures": {"random": [{"mtbf": 10, "mttr": 2}]},
    }
    nodes = [f"n{i}" for i in range(8)]

    def run(seed: int) -> pd.DataFrame:
        h = harness(cfg, nodes, seed=seed)
        for i, n in enumerate(nodes):
            h.every(
                0.3,
                lambda n=n: h.net.up[n] and h.net.send(n, bytes(500), "gallery"),
                start=0.01 * i,
                until=30.0,
            )
        h.env.run(30)
        return h.frame()

    a, b = run(5), run(5)
    pd.testing.assert_frame_equal(a, b)
    assert not a.equals(run(6))
