"""Delay-tolerant fusion traffic: store-and-forward, epidemic, TTL and buffer policies."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import TypeAdapter

from simnet.fusion.config import FusionConfig
from simnet.fusion.dissemination import DisseminationConfig, make_disseminator
from simnet.network.base import Delivery
from tests.network.helpers import Harness, harness


def _dtn(
    tmp_path: Path, trace: str, nodes: list[str], dissemination: dict
) -> tuple[Harness, dict, dict[str, list[Delivery]]]:
    path = tmp_path / "contacts.txt"
    path.write_text(trace)
    cfg = {"topology": {"kind": "trace", "path": str(path)}, "link": {"latency": 0.01}}
    h = harness(cfg, nodes)
    if dissemination["kind"] != "broadcast":
        dissemination = {"contact_poll_s": 0.1, **dissemination}
    dcfg = TypeAdapter(DisseminationConfig).validate_python(dissemination)
    routers = {n: make_disseminator(dcfg, i, n, h.net) for i, n in enumerate(nodes)}
    got: dict[str, list[Delivery]] = {n: [] for n in nodes}

    def handler(node: str):  # type: ignore[no-untyped-def]
        def on(d: Delivery) -> None:
            inner = routers[node].receive(d)
            if inner is not None:
                got[node].append(inner)

        return on

    for n in nodes:
        h.net.attach(n, handler(n))
    return h, routers, got


TWO_CONTACTS = "0 CONN a b up\n5 CONN a b down\n10 CONN b c up\n15 CONN b c down\n"


@pytest.mark.parametrize("kind", ["store_forward", "epidemic"])
def test_a_gallery_crosses_two_disjoint_contacts(tmp_path: Path, kind: str) -> None:
    h, routers, got = _dtn(tmp_path, TWO_CONTACTS, ["a", "b", "c"], {"kind": kind})
    h.env.run(until=1.0)
    routers["a"].send(b"gallery-of-a", "gallery")
    h.env.run(until=20.0)
    assert [d.payload for d in got["b"]] == [b"gallery-of-a"]
    (d,) = got["c"]
    assert (d.src, d.payload, d.kind, d.hops, d.sent_at) == (
        "a",
        b"gallery-of-a",
        "gallery",
        2,
        1.0,
    )
    assert 10.0 <= d.delivered_at <= 10.0 + 0.1 + 0.05  # at the b–c contact (poll + link)
    s = h.net.summary()["dissemination"]
    assert s["bundles"] == 1 and s["delivery_ratio"] == 1.0
    assert routers["b"].buffer  # b still carries it (TTL 60 s)
    assert s["aoi_s"]["pairs"] == 2


def test_plain_broadcast_is_lost_between_contacts(tmp_path: Path) -> None:
    h, routers, got = _dtn(tmp_path, TWO_CONTACTS, ["a", "b", "c"], {"kind": "broadcast"})
    h.env.run(until=1.0)
    routers["a"].send(b"gallery-of-a", "gallery")
    h.env.run(until=20.0)
    assert len(got["b"]) == 1 and got["c"] == []


def test_ttl_expires_in_the_relay_buffer(tmp_path: Path) -> None:
    h, routers, got = _dtn(
        tmp_path, TWO_CONTACTS, ["a", "b", "c"], {"kind": "store_forward", "ttl_s": 3.0}
    )
    h.env.run(until=1.0)
    routers["a"].send(b"g", "gallery")
    h.env.run(until=20.0)
    assert len(got["b"]) == 1 and got["c"] == []
    s = h.net.summary()["dissemination"]
    assert s["dropped"] == {"buffer": 0, "ttl": 2}  # at a and at b
    assert s["delivery_ratio"] == pytest.approx(1 / 2)
    assert not routers["b"].buffer
    assert 2.9 < s["max_hold_s"] <= 3.1  # held until the TTL passed


@pytest.mark.parametrize(
    ("policy", "kept"), [("drop_oldest", [b"2", b"3"]), ("drop_youngest", [b"1", b"2"])]
)
def test_buffer_drops_by_policy(tmp_path: Path, policy: str, kept: list[bytes]) -> None:
    trace = "10 CONN a b up\n"
    h, routers, got = _dtn(
        tmp_path,
        trace,
        ["a", "b"],
        {"kind": "store_forward", "buffer_bundles": 2, "policy": policy},
    )
    for k in (1, 2, 3):  # no contact yet: all three wait in a's buffer of two
        h.env.run(until=float(k))
        routers["a"].send(str(k).encode(), "gallery")
    h.env.run(until=12.0)
    assert [d.payload for d in got["b"]] == kept
    assert h.net.summary()["dissemination"]["dropped"]["buffer"] == 1


CHAIN = (
    "0 CONN a b up\n2 CONN a b down\n3 CONN b c up\n5 CONN b c down\n"
    "6 CONN c d up\n8 CONN c d down\n9 CONN d e up\n11 CONN d e down\n"
    "12 CONN e a up\n14 CONN e a down\n"
)


def test_epidemic_reaches_every_node_of_a_connected_over_time_trace(tmp_path: Path) -> None:
    nodes = ["a", "b", "c", "d", "e"]
    h, routers, got = _dtn(tmp_path, CHAIN, nodes, {"kind": "epidemic"})
    h.env.run(until=0.5)
    routers["a"].send(b"from-a", "gallery")
    routers["c"].send(b"from-c", "gallery")
    h.env.run(until=20.0)
    for n in nodes:
        want = {b"from-a", b"from-c"} - {f"from-{n}".encode()}
        assert {d.payload for d in got[n]} == want, n
    s = h.net.summary()["dissemination"]
    assert s["delivery_ratio"] == 1.0 and s["delivered_pairs"] == 8
    assert s["duplicates"] == 0  # the summary vectors kept every copy useful
    assert s["summary_vectors"] == 10  # both ends of each of the five contacts


def test_store_forward_without_summary_vectors_sends_duplicates(tmp_path: Path) -> None:
    nodes = ["a", "b", "c", "d", "e"]
    h, routers, got = _dtn(tmp_path, CHAIN, nodes, {"kind": "store_forward"})
    h.env.run(until=0.5)
    routers["a"].send(b"from-a", "gallery")
    h.env.run(until=20.0)
    assert all(len(got[n]) == 1 for n in "bcde")
    s = h.net.summary()["dissemination"]
    # at the e–a contact e sends a its own bundle back and a sends it to e: both duplicates
    assert s["duplicates"] == 2


def test_fusion_config_accepts_the_shorthand() -> None:
    cfg = FusionConfig.model_validate({"dissemination": "epidemic"})
    assert cfg.dissemination.kind == "epidemic"
    assert FusionConfig.model_validate({}).dissemination.kind == "broadcast"
