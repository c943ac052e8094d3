"""How fusion messages travel: one-hop broadcasts, or delay-tolerant bundles.

``broadcast`` (the default) hands every gallery / control / detection message to
the network as a broadcast, as before. ``store_forward`` and ``epidemic`` wrap it
in a *bundle* (The ONE simulator's message) that every node keeps in a finite
buffer until its TTL passes, and hands to nodes it meets later, so a gallery
crosses a network that is never connected end to end:

- ``store_forward``: on every contact (a neighbour that was not one at the last
  check) and for every new bundle, a node unicasts to its current neighbours each
  buffered bundle it has not yet sent to that neighbour. It does not know what the
  neighbour already holds, so copies received from several relays are duplicates
  (suppressed at the receiver by bundle id, but they use airtime).
- ``epidemic`` (Vahdat & Becker 2000, The ONE's EpidemicRouter): on contact both
  nodes send a *summary vector*, the ids of the bundles they hold (6 bytes each),
  and each then sends only the bundles the other lacks.

Contacts are found by polling the network's neighbour list every
``contact_poll_s``. A full buffer drops by ``policy``: ``drop_oldest`` the
bundle created first, ``drop_youngest`` the one created last (possibly the
arriving one). The first copy of a bundle a node receives is delivered to its
fusion agent; the log of those first receipts gives the delivery ratio over all
nodes and the age of information of the galleries each node holds.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from typing import Annotated, Any, Literal

import pandas as pd
from pydantic import Field

from analysis.communication import age_of_information
from simnet.configbase import Section
from simnet.network.base import Delivery, Network

_BUNDLE = struct.Struct("<4sHIddH")  # magic, origin, seq, created_at, expires, hops
_SV_HEAD = struct.Struct("<4sI")  # magic, count
_SV_ID = struct.Struct("<HI")  # origin, seq
BUNDLE_MAGIC, SUMMARY_MAGIC = b"BNDL", b"SVEC"
BundleId = tuple[int, int]


# --- configuration -------------------------------------------------------------------------


class BroadcastDissemination(Section):
    """Every message is one network broadcast to the current neighbours."""

    kind: Literal["broadcast"] = "broadcast"


class DelayTolerant(Section):
    """Bundles kept in a buffer and carried to later contacts (see the module docstring)."""

    kind: Literal["store_forward", "epidemic"]
    ttl_s: float = Field(60.0, gt=0, description="bundle lifetime after creation, s")
    buffer_bytes: int | None = Field(
        1_000_000, gt=0, description="bundle buffer per node, bytes; null = unlimited"
    )
    buffer_bundles: int | None = Field(None, gt=0, description="bundles per node; null = any")
    policy: Literal["drop_oldest", "drop_youngest"] = Field(
        "drop_oldest", description="on a full buffer drop the bundle created first / last"
    )
    contact_poll_s: float = Field(0.5, gt=0, description="neighbour list checked every, s")


DisseminationConfig = Annotated[BroadcastDissemination | DelayTolerant, Field(discriminator="kind")]


def dissemination_from(value: Any) -> Any:
    """Accept ``fusion.dissemination: epidemic`` as shorthand for ``{kind: epidemic}``."""
    return {"kind": value} if isinstance(value, str) else value


# --- the one-hop default -------------------------------------------------------------------


class Broadcaster:
    """Today's behaviour: one broadcast per message, deliveries passed through."""

    def __init__(self, node_id: str, network: Network) -> None:
        self.node_id, self.network = node_id, network

    def send(self, payload: bytes, kind: str) -> None:
        self.network.send(self.node_id, payload, kind)

    def receive(self, delivery: Delivery) -> Delivery | None:
        return delivery

    def reset(self) -> None:
        """Nothing is buffered."""


# --- delay-tolerant bundles ----------------------------------------------------------------


@dataclass
class Bundle:
    """A message carried hop by hop; ``payload`` is the fusion message's bytes."""

    id: BundleId
    kind: str
    payload: bytes
    created_at: float
    expires: float
    hops: int

    @property
    def size(self) -> int:
        return _BUNDLE.size + len(self.payload)

    def encode(self) -> bytes:
        head = _BUNDLE.pack(BUNDLE_MAGIC, *self.id, self.created_at, self.expires, self.hops)
        return head + self.payload


class BundleLog:
    """First receipts and drops of every node's bundles (one per run, shared by nodes)."""

    def __init__(self, nodes: list[str]) -> None:
        self.nodes = nodes
        self.rows: list[tuple[str, str, str, float, float, int]] = []  # holder, origin, …
        self.created: list[tuple[str, str]] = []  # (origin, kind) per bundle
        self.dropped = {"buffer": 0, "ttl": 0}
        self.duplicates = 0
        self.summaries = 0
        self.max_hold_s = 0.0

    def summary(self, duration_s: float) -> dict[str, Any]:
        """Bundle delivery over all other nodes, AoI of held galleries, drops."""
        n = len(self.nodes)
        cols = ["dst", "src", "kind", "sent_at", "delivered_at", "hops"]
        got = pd.DataFrame(self.rows, columns=cols)
        want = len(self.created) * max(n - 1, 1)
        out: dict[str, Any] = {
            "bundles": len(self.created),
            "delivered_pairs": len(got),
            "delivery_ratio": len(got) / want if want else None,
            "dropped": dict(self.dropped),
            "duplicates": self.duplicates,
            "summary_vectors": self.summaries,
            "max_hold_s": self.max_hold_s,
        }
        if duration_s > 0:
            out["aoi_s"] = age_of_information(got, self.nodes, duration_s)
            out["aoi_s_by_node"] = {
                node: age_of_information(got[got["dst"] == node], self.nodes, duration_s)["mean"]
                for node in self.nodes
            }
        return out


class BundleRouter:
    """One node's bundle buffer and forwarding (``store_forward`` or ``epidemic``).

    Parameters
    ----------
    index : int
        The node's position in the sensor list (bundle ids are ``(index, seq)``).
    node_id : str
    cfg : DelayTolerant
    network : Network
    log : BundleLog
        The run's shared log.
    """

    def __init__(
        self, index: int, node_id: str, cfg: DelayTolerant, network: Network, log: BundleLog
    ) -> None:
        self.index, self.node_id, self.cfg = index, node_id, cfg
        self.network, self.log = network, log
        self.epidemic = cfg.kind == "epidemic"
        self.seq = 0
        self.reset()
        env = network.env
        env.timeout(cfg.contact_poll_s).callbacks.append(self._poll)

    def reset(self) -> None:
        """Forget the buffer and contacts (a node restart)."""
        self.buffer: dict[BundleId, Bundle] = {}
        self.buffered_bytes = 0
        self.seen: set[BundleId] = set()
        self.sent_to: dict[str, set[BundleId]] = {}
        self.known: dict[str, set[BundleId]] = {}
        self.neighbours: set[str] = set()
        self.arrived: dict[BundleId, float] = {}

    # --- sending and receiving ------------------------------------------------------------

    def send(self, payload: bytes, kind: str) -> None:
        """A new message of this node: buffer it and offer it to the neighbours."""
        now = float(self.network.env.now)
        self.seq += 1
        b = Bundle((self.index, self.seq), kind, payload, now, now + self.cfg.ttl_s, 0)
        self.log.created.append((self.node_id, kind))
        self.seen.add(b.id)
        if self._store(b, now):
            self._offer(b, self._current_neighbours())

    def receive(self, delivery: Delivery) -> Delivery | None:
        """A bundle or summary vector from a neighbour; returns what the agent should see."""
        data, via = delivery.payload, delivery.src
        if data[:4] == SUMMARY_MAGIC:
            self._on_summary(via, data)
            return None
        if data[:4] != BUNDLE_MAGIC or len(data) < _BUNDLE.size:
            return delivery  # not a bundle: let the agent reject or use it
        _m, origin, seq, created, expires, hops = _BUNDLE.unpack_from(data)
        bid = (origin, seq)
        self._memory().setdefault(via, set()).add(bid)  # via has it: never send it back
        if bid in self.seen:
            self.log.duplicates += 1
            return None
        self.seen.add(bid)
        now = float(self.network.env.now)
        b = Bundle(bid, delivery.kind, data[_BUNDLE.size :], created, expires, hops + 1)
        origin_id = self.network.nodes[origin]
        self.log.rows.append((self.node_id, origin_id, b.kind, created, now, b.hops))
        if now <= expires and self._store(b, now):
            self._offer(b, self._current_neighbours() - {via})
        return Delivery(
            delivery.msg_id, origin_id, self.node_id, b.kind, b.payload, created, now, b.hops
        )

    # --- buffer ----------------------------------------------------------------------------

    def _store(self, b: Bundle, now: float) -> bool:
        """Admit ``b`` by the buffer policy; False if it was the one dropped."""
        self._expire(now)
        cfg = self.cfg
        if cfg.buffer_bytes is not None and b.size > cfg.buffer_bytes:
            self.log.dropped["buffer"] += 1
            return False
        self.buffer[b.id] = b
        self.buffered_bytes += b.size
        self.arrived[b.id] = now
        while self._over():
            pick = min if cfg.policy == "drop_oldest" else max
            victim = pick(self.buffer.values(), key=lambda x: (x.created_at, x.id))
            self._remove(victim.id, now)
            self.log.dropped["buffer"] += 1
        return b.id in self.buffer

    def _over(self) -> bool:
        cfg = self.cfg
        return (cfg.buffer_bytes is not None and self.buffered_bytes > cfg.buffer_bytes) or (
            cfg.buffer_bundles is not None and len(self.buffer) > cfg.buffer_bundles
        )

    def _remove(self, bid: BundleId, now: float) -> None:
        b = self.buffer.pop(bid)
        self.buffered_bytes -= b.size
        held = now - self.arrived.pop(bid)
        self.log.max_hold_s = max(self.log.max_hold_s, held)

    def _expire(self, now: float) -> None:
        for bid in [k for k, b in self.buffer.items() if b.expires < now]:
            self._remove(bid, now)
            self.log.dropped["ttl"] += 1

    # --- contacts --------------------------------------------------------------------------

    def _current_neighbours(self) -> set[str]:
        return set(self.network.neighbours(self.node_id))

    def _poll(self, _ev: Any) -> None:
        env = self.network.env
        env.timeout(self.cfg.contact_poll_s).callbacks.append(self._poll)
        now = float(env.now)
        self._expire(now)
        current = self._current_neighbours()
        new = sorted(current - self.neighbours)
        self.neighbours = current
        if not self.network.up.get(self.node_id, True):
            return
        for nb in new:
            if self.epidemic:
                self._send_summary(nb)
            else:
                self._send_missing(nb, self.sent_to.get(nb, set()))

    def _send_summary(self, nb: str) -> None:
        ids = sorted(self.buffer)
        body = b"".join(_SV_ID.pack(o, s) for o, s in ids)
        self.network.send(
            self.node_id, _SV_HEAD.pack(SUMMARY_MAGIC, len(ids)) + body, "summary", nb
        )
        self.log.summaries += 1

    def _on_summary(self, via: str, data: bytes) -> None:
        _m, count = _SV_HEAD.unpack_from(data)
        has = {_SV_ID.unpack_from(data, _SV_HEAD.size + k * _SV_ID.size) for k in range(count)}
        known = self.known.setdefault(via, set())
        known |= has
        self._expire(float(self.network.env.now))
        self._send_missing(via, known)

    def _send_missing(self, nb: str, has: set[BundleId]) -> None:
        for bid in sorted(self.buffer, key=lambda k: (self.buffer[k].created_at, k)):
            if bid not in has:
                self._unicast(self.buffer[bid], nb)

    def _memory(self) -> dict[str, set[BundleId]]:
        """Per neighbour, bundles it is known to hold (epidemic) or was sent (store_forward)."""
        return self.known if self.epidemic else self.sent_to

    def _offer(self, b: Bundle, neighbours: set[str]) -> None:
        memory = self._memory()
        for nb in sorted(neighbours):
            if b.id not in memory.get(nb, ()):
                self._unicast(b, nb)

    def _unicast(self, b: Bundle, nb: str) -> None:
        self._memory().setdefault(nb, set()).add(b.id)
        self.network.send(self.node_id, b.encode(), b.kind, nb)


def make_disseminator(
    cfg: BroadcastDissemination | DelayTolerant, index: int, node_id: str, network: Network
) -> Broadcaster | BundleRouter:
    """The node's dissemination layer; delay-tolerant ones share one :class:`BundleLog`."""
    if isinstance(cfg, BroadcastDissemination):
        return Broadcaster(node_id, network)
    log = network.extras.get("bundles")
    if log is None:
        log = network.extras["bundles"] = BundleLog(list(network.nodes))
        network.summary_hooks.append(("dissemination", lambda: log.summary(float(network.env.now))))
    return BundleRouter(index, node_id, cfg, network, log)


__all__ = [
    "BroadcastDissemination",
    "Broadcaster",
    "Bundle",
    "BundleLog",
    "BundleRouter",
    "DelayTolerant",
    "DisseminationConfig",
    "make_disseminator",
]
