"""The packet-level network model on the SimPy clock.

Cost per event is small and constant: a transmission sets its interface's
busy-until time and schedules one timeout per distinct arrival time (all receivers
of a broadcast with equal delay share one); a waiting queue costs one wake-up per
transmission; there is no SimPy process per packet. Semantics:

- A broadcast reaches the usable neighbours at the moment it starts transmitting;
  each receiver draws its own loss. On a ``shared`` interface one airtime is paid
  at the slowest receiver's rate; on ``per_link`` interfaces each link sends a copy.
  A broadcast with no usable neighbour still takes its airtime but leaves no row
  (``stats["silent_transmissions"]``); nodes out of range or behind a closed
  window are not neighbours, so only unicasts record ``link_down`` at sending.
- Sizes: bytes on air = payload + ``header_bytes`` + fragments × ``fragment_header_bytes``
  with ``ceil((payload + header) / mtu)`` fragments; the ``bytes`` column holds it.
- Airtime = bytes on air / rate; arrival = end of airtime + latency (+ jitter), kept
  FIFO per link direction unless ``reorder``.
- A message on a link that goes down before it arrives is lost (``link_down``)
  unless ``delivery.in_flight: delivered``. A unicast whose link is down when it
  would be sent is held until the link is usable or the TTL passes (``ttl``), or
  dropped (``link_down``) if the link cannot come up or holding is off.
- A node that is down sends, receives and forwards nothing; copies arriving at it
  are ``node_down``; its queue is dropped (``node_down``) when it crashes.
- With forwarding, every node hands a message to its handler once (first copy)
  and relays it while ``hops < hop_limit``; later copies are recorded (they used
  airtime) as delivered, without a handler call.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any

import pandas as pd
import simpy

from analysis.communication import communication_metrics, jsonable
from simnet.network.base import Delivery, Handler, Network
from simnet.network.config import NetworkConfig
from simnet.network.connectivity import Connectivity
from simnet.network.draws import DrawStream
from simnet.network.interface import Message, Transmitter, Tx
from simnet.network.links import Link
from simnet.network.record_stream import IntendedLog
from simnet.network.records import RecordTable

_INF = float("inf")
_Arrival = tuple[Link, int, int]  # link, record row, link epoch at sending
_SLOTTED_DELIVERY = "__slots__" in Delivery.__dict__


def make_delivery(
    msg_id: int,
    src: str,
    dst: str,
    kind: str,
    payload: bytes,
    sent_at: float,
    delivered_at: float,
    hops: int,
) -> Delivery:
    """A :class:`Delivery`, built without the frozen-dataclass ``__init__``.

    A frozen dataclass initialises each field through ``object.__setattr__``, about a
    microsecond per delivery here; filling the instance dictionary gives the same
    (still frozen) object.
    """
    if _SLOTTED_DELIVERY:
        return Delivery(msg_id, src, dst, kind, payload, sent_at, delivered_at, hops)
    d = object.__new__(Delivery)
    d.__dict__.update(
        msg_id=msg_id,
        src=src,
        dst=dst,
        kind=kind,
        payload=payload,
        sent_at=sent_at,
        delivered_at=delivered_at,
        hops=hops,
    )
    return d


def fifo_delay(now: float, last: float) -> float:
    """The smallest delay with ``now + delay >= last`` in floating point.

    SimPy schedules at ``now + delay``; events at equal times keep their scheduling
    order, so a copy scheduled at the previous arrival time still arrives after it.
    """
    delay = last - now
    while now + delay < last:
        delay = math.nextafter(delay, math.inf)
    return delay


class PacketNetwork(Network):
    """Links with latency, rate, queues, loss and time-varying connectivity.

    Parameters
    ----------
    env : simpy.Environment
    cfg : NetworkConfig
    nodes : list of str
    conn : Connectivity
        Link state; the topology and dynamics drivers change it.
    gossip_draws : DrawStream
        Stream for gossip neighbour choices.

    Attributes
    ----------
    records : RecordTable
        The ``messages`` rows (a sequence of ``MessageRecord``; ``to_frame()``).
    drivers : list of callable
        Started by :meth:`start` (topology, windows, failures).
    """

    def __init__(
        self,
        env: simpy.Environment,
        cfg: NetworkConfig,
        nodes: list[str],
        conn: Connectivity,
        gossip_draws: DrawStream,
    ) -> None:
        super().__init__(env, nodes)
        n = len(self.nodes)
        self.cfg, self.conn = cfg, conn
        conn.on_maybe_up = self._release_held
        self.records: RecordTable = RecordTable()  # type: ignore[assignment]
        self._live: weakref.WeakSet[Message] = weakref.WeakSet()  # messages that may still act
        self.index = {name: i for i, name in enumerate(self.nodes)}
        self._up, self._down_count = [True] * n, [0] * n
        self._handlers: list[Handler | None] = [None] * n
        iface = cfg.interface
        self._shared = iface.kind == "shared"
        self._tr = [self._new_transmitter() for _ in range(n)]
        self._link_tr: dict[tuple[int, int], Transmitter] = {}
        self._header, self._mtu = iface.header_bytes, iface.mtu_bytes
        self._frag_header = iface.fragment_header_bytes
        fwd = cfg.forwarding
        self._forward = fwd.kind if fwd.kind != "none" and fwd.hop_limit > 1 else None
        self._hop_limit, self._fanout, self._gossip = fwd.hop_limit, fwd.fanout, gossip_draws
        dl = cfg.delivery
        self._ttl = _INF if dl.ttl is None else dl.ttl
        self._hold, self._in_flight_lost = dl.hold_while_down, dl.in_flight == "lost"
        self._held: dict[tuple[int, int], list[Tx]] = {}
        rates = {o.rate_bps for o in cfg.links if o.rate_bps is not None}
        self._same_rate = not rates or rates == {cfg.link.rate_bps}
        rate = cfg.link.rate_bps
        self._default_byte_rate = _INF if rate is None else rate / 8.0
        self._next_tx = 0
        self.stats = {"sends_while_down": 0, "silent_transmissions": 0}
        #: Per message sent: (id, src, final dst or "", kind, intended recipients).
        self.intended = IntendedLog()
        self.drivers: list[Callable[[], None]] = []
        self.range_driver: Any = None
        self._started = self.finished = False

    def _new_transmitter(self) -> Transmitter:
        i = self.cfg.interface
        return Transmitter(i.buffer_bytes, i.buffer_messages, i.policy)

    # --- public interface ------------------------------------------------------------------

    def attach(self, node: str, handler: Handler) -> None:
        super().attach(node, handler)
        self._handlers[self.index[node]] = handler

    def neighbours(self, node: str) -> list[str]:
        up, names = self._up, self.nodes
        return [names[lk.dst] for lk in self.conn.usable_out(self.index[node]) if up[lk.dst]]

    def send(self, src: str, payload: bytes, kind: str, dst: str | None = None) -> int:
        self._next_id += 1
        mid = self._next_id
        s = self.index[src]
        if not self._up[s]:
            self.stats["sends_while_down"] += 1
            return mid
        d = -1 if dst is None else self.index[dst]
        if d >= 0:
            recipients = 1
        elif self._forward is not None:
            recipients = max(len(self.nodes) - 1, 1)
        else:
            recipients = max(len(self.conn.out[s]), 1)  # to nobody: one undelivered
        self.intended.append((mid, src, "" if dst is None else dst, kind, recipients))
        now = float(self.env.now)
        size = len(payload) + self._header
        mtu = self._mtu
        nfrag = 1 if mtu is None or size <= mtu else -(-size // mtu)
        seen = {s} if self._forward is not None else None
        size += nfrag * self._frag_header
        msg = Message(mid, s, kind, payload, now, size, nfrag, d, seen, now + self._ttl)
        self._live.add(msg)
        hop = d
        if seen is not None and d >= 0 and not self.conn.usable(self.conn.link(s, d)):
            hop = -1  # not a neighbour now: flood towards it
        tx = Tx(msg, s, hop, 1)
        if not self._shared:
            self._submit(tx)
            return mid
        tr = self._tr[s]
        if tr.queue or tr.busy_until > now:
            self._enqueue(tr, tx)
            return mid
        if hop >= 0:  # idle interface, unicast over a usable link: straight on air
            lk = self.conn.links.get((s, hop))
            if lk is not None and self.conn.usable(lk):
                self._transmit_one(tr, tx, lk, now)
                return mid
        self._transmit(tr, tx, now)
        return mid

    def set_node_up(self, node: str, up: bool) -> None:
        i = self.index[node]
        if self._up[i] != up:
            self._up[i] = up
            if not up:
                self._drop_queues_of(i)
        super().set_node_up(node, up)

    def start(self) -> None:
        """Apply the t = 0 connectivity and schedule topology changes and failures."""
        if self._started:
            return
        self._started = True
        for start in self.drivers:
            start()

    def crash(self, node: int) -> None:
        """One failure source takes ``node`` down (failures nest)."""
        self._down_count[node] += 1
        self.set_node_up(self.nodes[node], False)

    def recover(self, node: int) -> None:
        """One failure source releases ``node``; it is up when none holds it."""
        self._down_count[node] -= 1
        if self._down_count[node] == 0:
            self.set_node_up(self.nodes[node], True)

    def finish(self) -> None:
        """Record messages still waiting in a queue at the end (not delivered, no reason)."""
        if self.finished:
            return
        self.finished = True
        for tr in [*self._tr, *self._link_tr.values()]:
            for tx in tr.clear():
                self._record_unsent(tx, "")

    @property
    def transmissions(self) -> int:
        """Transmissions put on air so far (a broadcast counts once)."""
        return self._next_tx

    def records_frame(self) -> pd.DataFrame:
        """The ``messages`` table (every ``MessageRecord`` field as a column), rows in the
        order they were recorded (a streamed table: after :meth:`close_records`)."""
        return self.records.to_frame()

    def stream_records(self, folder: Path) -> Path:
        """Stream the ``messages`` rows, sorted by send time, to ``folder`` while the run
        goes (see :mod:`simnet.network.record_stream`); returns the table's file."""
        self.records.stream(folder, self.horizon)
        self.intended.stream(folder)
        return self.records.stream_out.path

    def close_records(self) -> None:
        """End of the run (after :meth:`finish`): write out the streamed rows still held."""
        self.records.close()
        self.intended.close()

    def horizon(self) -> float:
        """A time, s, before which no message is live: every row sent earlier is final."""
        oldest = min((m.sent_at for m in self._live), default=_INF)
        return min(float(self.env.now), oldest)

    def intended_frame(self) -> pd.DataFrame:
        """Every message sent: ``id, src, dst`` ("" = broadcast), ``kind``, ``recipients``.

        ``recipients`` is who the message was meant for when it was sent: the final
        destination of a unicast (1); every other node when forwarding floods or
        gossips; otherwise the sender's neighbours in the topology at that moment,
        whatever the state of windows, failures and partitions (at least 1, so a
        broadcast to nobody counts as one undelivered).
        """
        return self.intended.frame()

    def summary(self) -> dict[str, Any]:
        """Figures for ``metrics.json["network"]`` (see :mod:`analysis.communication`)."""
        duration = float(self.env.now)
        out: dict[str, Any] = {"transmissions": self._next_tx, **self.stats}
        if duration > 0:
            frame, intended = self.records_frame(), self.intended_frame()
            out.update(communication_metrics(frame, self.nodes, duration, intended))
        if self.range_driver is not None:
            out["range_updates"] = self.range_driver.updates
        for key, fn in self.summary_hooks:
            out[key] = fn()
        return jsonable(out)

    # --- queueing --------------------------------------------------------------------------

    def _submit(self, tx: Tx) -> None:
        if self._shared:
            self._enqueue(self._tr[tx.via], tx)
        elif tx.dst >= 0:
            self._enqueue(self._transmitter_of(tx.via, tx.dst), tx)
        else:
            for lk in self.conn.usable_out(tx.via):
                copy = Tx(tx.msg, tx.via, lk.dst, tx.hops)
                self._enqueue(self._transmitter_of(tx.via, lk.dst), copy)

    def _transmitter_of(self, i: int, j: int) -> Transmitter:
        tr = self._link_tr.get((i, j))
        if tr is None:
            tr = self._link_tr[(i, j)] = self._new_transmitter()
        return tr

    def _enqueue(self, tr: Transmitter, tx: Tx) -> None:
        now = self.env.now
        if not tr.queue and tr.busy_until <= now:
            self._transmit(tr, tx, now)
            return
        for dropped in tr.admit(tx):
            self._record_unsent(dropped, "buffer")
        if tr.queue and not tr.wake_pending:
            self._schedule_wake(tr, now)

    def _schedule_wake(self, tr: Transmitter, now: float) -> None:
        tr.wake_pending = True
        ev = self.env.timeout(max(tr.busy_until - now, 0.0))
        ev.callbacks.append(partial(self._wake, tr))

    def _wake(self, tr: Transmitter, _ev: simpy.Event) -> None:
        tr.wake_pending = False
        now = self.env.now
        tr.busy_until = min(tr.busy_until, now)  # woken at busy_until: free now
        while tr.queue and tr.busy_until <= now:
            self._transmit(tr, tr.pop(), now)
        if tr.queue:
            self._schedule_wake(tr, now)

    # --- transmission and arrival ----------------------------------------------------------

    def _transmit(self, tr: Transmitter, tx: Tx, now: float) -> None:
        msg = tx.msg
        if now > msg.expires:
            self._record_unsent(tx, "ttl")
            return
        conn = self.conn
        if tx.dst >= 0:
            lk = conn.links.get((tx.via, tx.dst))
            if lk is None or not conn.usable(lk):
                self._link_unavailable(tx)
            else:
                self._transmit_one(tr, tx, lk, now)
            return
        links = conn.usable_out(tx.via)
        if not links:
            tr.busy_until = now + msg.size / self._default_byte_rate
            self.stats["silent_transmissions"] += 1
            return
        rate = links[0].byte_rate if self._same_rate else min(lk.byte_rate for lk in links)
        airtime = msg.size / rate
        tr.busy_until = end = now + airtime
        txid = self._next_tx
        self._next_tx += 1
        names, nfrag, frag_dt = self.nodes, msg.nfrag, airtime / msg.nfrag
        meta = (msg.id, names[msg.origin], msg.kind, msg.size, tx.hops, msg.sent_at, names[tx.via])
        first = self.records.add_many(meta, [names[lk.dst] for lk in links], txid)
        dropped = self.records.dropped_reason
        groups: dict[float, list[_Arrival]] = {}
        for row, lk in enumerate(links, first):
            loss = lk.loss
            if loss is not None and loss.lost(now, frag_dt, nfrag):
                dropped[row] = "loss"
                continue
            delay = end + (lk.latency if lk.delay is None else lk.delay()) - now
            if lk.fifo:
                if now + delay < lk.last_arrival:
                    delay = fifo_delay(now, lk.last_arrival)
                lk.last_arrival = now + delay
            group = groups.get(delay)
            if group is None:
                groups[delay] = [(lk, row, lk.epoch)]
            else:
                group.append((lk, row, lk.epoch))
        timeout, arrive = self.env.timeout, self._arrive
        for delay, group in groups.items():
            timeout(delay).callbacks.append(partial(arrive, tx, group))

    def _transmit_one(self, tr: Transmitter, tx: Tx, lk: Link, now: float) -> None:
        """Unicast ``tx`` over the usable direction ``lk``."""
        msg = tx.msg
        airtime = msg.size / lk.byte_rate
        tr.busy_until = end = now + airtime
        txid = self._next_tx
        self._next_tx += 1
        row = tx.row
        if row < 0:
            names = self.nodes
            meta = (
                msg.id,
                names[msg.origin],
                msg.kind,
                msg.size,
                tx.hops,
                msg.sent_at,
                names[tx.via],
            )
            row = self.records.add(meta, names[lk.dst], txid)
        else:
            self.records.tx[row] = txid
        loss = lk.loss
        if loss is not None and loss.lost(now, airtime / msg.nfrag, msg.nfrag):
            self.records.dropped_reason[row] = "loss"
            return
        delay = end + (lk.latency if lk.delay is None else lk.delay()) - now
        if lk.fifo:
            if now + delay < lk.last_arrival:
                delay = fifo_delay(now, lk.last_arrival)
            lk.last_arrival = now + delay
        ev = self.env.timeout(delay)
        ev.callbacks.append(partial(self._arrive_one, tx, lk, row, lk.epoch))

    def _arrive_one(self, tx: Tx, lk: Link, row: int, epoch: int, ev: simpy.Event) -> None:
        self._arrive(tx, [(lk, row, epoch)], ev)

    def _arrive(self, tx: Tx, group: list[_Arrival], _ev: simpy.Event) -> None:
        """Copies of ``tx`` reach ``lk.dst`` for each ``(lk, row, epoch)`` in ``group``."""
        now = self.env.now
        msg, hops = tx.msg, tx.hops
        seen, final = msg.seen, msg.dst
        relay = seen is not None and hops < self._hop_limit and now <= msg.expires
        records, up, handlers, names = self.records, self._up, self._handlers, self.nodes
        delivered, dropped = records.delivered_at, records.dropped_reason
        check_link, usable = self._in_flight_lost, self.conn.usable
        origin = names[msg.origin]
        for lk, row, epoch in group:
            if check_link and (lk.epoch != epoch or not usable(lk)):
                dropped[row] = "link_down"
                continue
            d = lk.dst
            if not up[d]:
                dropped[row] = "node_down"
                continue
            delivered[row] = now
            if seen is not None:
                if d in seen:
                    continue  # a duplicate: it used airtime, the node already has it
                seen.add(d)
            if final < 0 or final == d:
                handler = handlers[d]
                if handler is not None:
                    handler(
                        make_delivery(
                            msg.id, origin, names[d], msg.kind, msg.payload, msg.sent_at, now, hops
                        )
                    )
            if relay and final != d:
                self._relay(msg, d, lk.src, hops + 1)

    def _relay(self, msg: Message, node: int, came_from: int, hops: int) -> None:
        if self._forward == "flood":
            self._submit(Tx(msg, node, -1, hops))
            return
        cands = [lk.dst for lk in self.conn.usable_out(node) if lk.dst != came_from]
        u = self._gossip.uniform
        for i in range(min(self._fanout, len(cands))):  # partial Fisher–Yates
            j = i + int(u() * (len(cands) - i))
            cands[i], cands[j] = cands[j], cands[i]
            self._submit(Tx(msg, node, cands[i], hops))

    # --- links down, held messages, drops --------------------------------------------------

    def _link_unavailable(self, tx: Tx) -> None:
        if not (self._hold and self.conn.may_come_up(tx.via, tx.dst)):
            self._record_unsent(tx, "link_down")
            return
        if tx.row < 0:
            tx.row = self._new_row(tx, tx.dst)
        self._held.setdefault((tx.via, tx.dst), []).append(tx)
        if tx.msg.expires < _INF:
            ev = self.env.timeout(max(tx.msg.expires - self.env.now, 0.0))
            ev.callbacks.append(partial(self._expire_held, tx))

    def _expire_held(self, tx: Tx, _ev: simpy.Event) -> None:
        key = (tx.via, tx.dst)
        held = self._held.get(key)
        if held is not None and tx in held:
            held.remove(tx)
            if not held:
                del self._held[key]
            self.records.dropped_reason[tx.row] = "ttl"

    def _release_held(self) -> None:
        if not self._held:
            return
        for key in list(self._held):
            if self.conn.usable(self.conn.link(*key)):
                for tx in self._held.pop(key):
                    self._submit(tx)

    def _drop_queues_of(self, node: int) -> None:
        trs = [self._tr[node]] + [tr for (i, _), tr in self._link_tr.items() if i == node]
        for tr in trs:
            for tx in tr.clear():
                self._record_unsent(tx, "node_down")
        for key in [k for k in self._held if k[0] == node]:
            for tx in self._held.pop(key):
                self.records.dropped_reason[tx.row] = "node_down"

    def _new_row(self, tx: Tx, dst: int) -> int:
        msg, names = tx.msg, self.nodes
        meta = (msg.id, names[msg.origin], msg.kind, msg.size, tx.hops, msg.sent_at, names[tx.via])
        return self.records.add(meta, names[dst], -1)

    def _record_unsent(self, tx: Tx, reason: str) -> None:
        """Rows for a transmission that never went on air (``tx`` = -1)."""
        reasons = self.records.dropped_reason
        if tx.dst >= 0:
            row = tx.row if tx.row >= 0 else self._new_row(tx, tx.dst)
            reasons[row] = reason
            return
        for lk in self.conn.usable_out(tx.via):
            reasons[self._new_row(tx, lk.dst)] = reason
