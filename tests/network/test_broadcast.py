"""Broadcast: one airtime for all neighbours, one loss draw per neighbour."""

from __future__ import annotations

import pytest

from simnet.network.draws import DrawStream
from simnet.network.loss import Bernoulli
from tests.network.helpers import harness

RATE, LATENCY, SIZE = 80_000.0, 0.004, 1000


def _star(k: int, kind: str = "shared", loss: dict | None = None):  # type: ignore[no-untyped-def]
    cfg = {
        "topology": {"kind": "star"},
        "link": {"latency": LATENCY, "rate_bps": RATE, "loss": loss or {"kind": "none"}},
        "interface": {"kind": kind},
    }
    return harness(cfg, ["hub", *[f"n{i}" for i in range(k)]])


class CountingDraws(DrawStream):
    """A draw stream that counts its uniform draws."""

    def __init__(self, inner: DrawStream) -> None:
        super().__init__(inner.rng)
        self.count = 0

    def uniform(self) -> float:
        self.count += 1
        return super().uniform()


@pytest.mark.parametrize("k", [1, 3, 7])
def test_one_airtime_reaches_all_neighbours(k: int) -> None:
    h = _star(k)
    for _ in range(3):
        h.net.send("hub", bytes(SIZE), "gallery")
    h.env.run(5)
    airtime = SIZE * 8 / RATE  # 0.1 s
    for i in range(k):
        got = [d.delivered_at for d in h.inbox[f"n{i}"]]
        assert got == pytest.approx([j * airtime + LATENCY for j in (1, 2, 3)], abs=1e-12)
    df = h.frame()
    assert len(df) == 3 * k
    assert df.groupby("tx")["dst"].nunique().tolist() == [k, k, k]  # one transmission each
    assert h.net.transmissions == 3


def test_per_link_interfaces_pay_per_link_in_parallel() -> None:
    h = _star(4, kind="per_link")
    h.net.send("hub", bytes(SIZE), "gallery")
    h.net.send("hub", bytes(SIZE), "gallery")
    h.env.run(5)
    airtime = SIZE * 8 / RATE
    assert h.net.transmissions == 8
    for i in range(4):
        assert [d.delivered_at for d in h.inbox[f"n{i}"]] == pytest.approx(
            [airtime + LATENCY, 2 * airtime + LATENCY]
        )


def test_unicast_pays_per_destination() -> None:
    h = _star(3)
    for i in range(3):
        h.net.send("hub", bytes(SIZE), "gallery", f"n{i}")
    h.env.run(5)
    airtime = SIZE * 8 / RATE
    got = [h.inbox[f"n{i}"][0].delivered_at for i in range(3)]
    assert got == pytest.approx([(i + 1) * airtime + LATENCY for i in range(3)])


@pytest.mark.parametrize("k", [2, 5])
def test_broadcast_draws_one_loss_per_neighbour(k: int) -> None:
    h = _star(k, loss={"kind": "bernoulli", "p": 0.5})
    links = [h.net.conn.links[(0, j)] for j in range(1, k + 1)]
    assert all(isinstance(lk.loss, Bernoulli) for lk in links)
    spy = CountingDraws(links[0].loss.draws)  # type: ignore[union-attr]
    for lk in links:
        lk.loss.draws = spy  # type: ignore[union-attr]
    n = 400
    for _ in range(n):
        h.net.send("hub", bytes(10), "gallery")
    h.env.run(100)
    assert spy.count == n * k
    df = h.frame()
    per_tx = df.groupby("tx")["delivered_at"].apply(lambda s: s.notna().sum())
    # receivers decide independently: all-or-nothing outcomes are rare, not the rule
    assert 0 < (per_tx.isin([0, k])).mean() < 0.6
