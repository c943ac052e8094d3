"""Range-based links from moving platforms, and multi-hop forwarding."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.mobility import MobilityConfig, build_mobility
from simnet.network.rangelinks import pairs_within
from tests.network.helpers import harness


def _platform(start: list[float], goal: list[float], speed: float):  # type: ignore[no-untyped-def]
    cfg = MobilityConfig.model_validate(
        {"kind": "waypoints", "waypoints": [goal], "speed": speed, "mode": "once"}
    )
    return build_mobility(cfg, np.array(start), np.random.default_rng(0))


def test_range_link_appears_and_vanishes_as_platforms_pass() -> None:
    # a flies +x, b flies -x at 10 m/s each, 5 m apart in y: closing speed 20 m/s,
    # distance(t) = sqrt((200 - 20 t)^2 + 5^2); within 50 m for |200 - 20 t| <= sqrt(2475)
    mobs = {
        "a": _platform([-100, 0, 30], [100, 0], 10.0),
        "b": _platform([100, 5, 30], [-100, 5], 10.0),
    }
    period = 0.05
    cfg = {"topology": {"kind": "range", "range_m": 50.0, "period": period}}
    h = harness(cfg, ["a", "b"], positions=lambda n, t: mobs[n].position(t))
    log: list[tuple[float, bool]] = []
    probe = lambda: log.append((h.env.now, h.net.neighbours("a") == ["b"]))  # noqa: E731
    h.every(period, probe, start=period / 2, until=20.0)  # between updates: no ties
    h.env.run(20)
    half = np.sqrt(50.0**2 - 5.0**2) / 20.0
    t_in, t_out = 10.0 - half, 10.0 + half  # 7.513 s and 12.487 s
    times = np.array([t for t, _ in log])
    linked = np.array([x for _, x in log])
    # the link follows the last update (every 50 ms) exactly
    updated = np.floor(times / period) * period
    expected = (updated >= t_in) & (updated <= t_out)
    assert (linked == expected).all()
    assert linked.any() and not linked[0] and not linked[-1]
    assert h.net.range_driver.updates == pytest.approx(20.0 / period + 1, abs=1)


def test_pairs_within_matches_brute_force() -> None:
    rng = np.random.default_rng(3)
    pos = rng.uniform(0, 100, (200, 3))
    d = np.linalg.norm(pos[:, None] - pos[None], axis=2)
    i, j = np.nonzero(np.triu(d <= 12.0, 1))
    assert pairs_within(pos, 12.0).tolist() == sorted((i * 200 + j).tolist())


LINE = ["n0", "n1", "n2", "n3", "n4"]


@pytest.mark.parametrize(
    ("origin", "reached"),
    [("n0", {"n1": 1, "n2": 2}), ("n2", {"n0": 2, "n1": 1, "n3": 1, "n4": 2})],
)
def test_flooding_line_of_five_with_hop_limit_two(origin: str, reached: dict[str, int]) -> None:
    cfg = {
        "topology": {"kind": "line"},
        "link": {"latency": 0.01},
        "forwarding": {"kind": "flood", "hop_limit": 2},
    }
    h = harness(cfg, LINE)
    h.net.send(origin, b"gallery", "gallery")
    h.env.run(1)
    got = {n: [d.hops for d in h.inbox[n]] for n in LINE if h.inbox[n]}
    assert got == {n: [hops] for n, hops in reached.items()}  # each once, at its distance
    assert all(d.src == origin for n in got for d in h.inbox[n])
    df = h.frame()
    assert df["hops"].max() == 2
    assert set(df["id"]) == {1}


def test_flooding_suppresses_duplicates_on_a_ring() -> None:
    nodes = [f"n{i}" for i in range(6)]
    cfg = {"topology": {"kind": "ring"}, "forwarding": {"kind": "flood", "hop_limit": 6}}
    h = harness(cfg, nodes)
    h.net.send("n0", b"x", "gallery")
    h.env.run(1)
    assert all(len(h.inbox[n]) == (0 if n == "n0" else 1) for n in nodes)
    assert h.inbox["n3"][0].hops == 3
    # every node transmits once: 6 transmissions x 2 neighbours
    assert h.net.transmissions == 6 and len(h.frame()) == 12


def test_gossip_reaches_each_node_at_most_once() -> None:
    nodes = [f"n{i}" for i in range(30)]
    cfg = {
        "topology": {"kind": "erdos_renyi", "p": 0.2, "connected": True},
        "forwarding": {"kind": "gossip", "hop_limit": 5, "fanout": 2},
    }
    h = harness(cfg, nodes, seed=4)
    for k in range(20):
        h.env.timeout(k).callbacks.append(lambda _e: h.net.send("n0", b"x", "gallery"))
    h.env.run(30)
    for n in nodes:
        ids = [d.msg_id for d in h.inbox[n]]
        assert len(ids) == len(set(ids))
    reached = sum(len(h.inbox[n]) for n in nodes) / 20
    assert 5 < reached < 29  # gossip spreads beyond the neighbours, not necessarily to all


def test_unicast_to_non_neighbour_is_flooded_to_it() -> None:
    cfg = {"topology": {"kind": "line"}, "forwarding": {"kind": "flood", "hop_limit": 4}}
    h = harness(cfg, LINE)
    h.net.send("n0", b"x", "control", "n3")
    h.env.run(1)
    assert [d.hops for d in h.inbox["n3"]] == [3]
    assert all(not h.inbox[n] for n in ("n1", "n2", "n4"))  # relays do not consume it
