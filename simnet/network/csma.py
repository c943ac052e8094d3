"""A shared radio channel: CSMA/CA, a simplified IEEE 802.11 DCF, on the SimPy clock.

Every node has one MAC queue (``network.interface`` buffer; overflow is dropped
as ``queue``) and contends for the channel with the frame at its head:

- *Backoff*: a frame draws ``b ~ U{0..CW}`` slots (``CW = cw_min`` for a new frame).
  Once the node has sensed the channel idle for DIFS it counts down one slot per
  idle slot and transmits when the count reaches 0; a transmission it senses
  (any node within ``carrier_sense_m``) freezes the count, keeping the slots not
  yet fully counted, and the countdown resumes DIFS after the channel is idle
  again. Nodes whose counts reach 0 in the same slot collide.
- *Frame*: a message is one MAC transmission (its fragments sent back to back);
  airtime = ``nfrag · phy_header_s + 8 · bytes / rate_bps + (nfrag − 1) · sifs_s``.
- *Reception*: a receiver (a usable neighbour in the topology at the start)
  loses the frame (``collision``) when another node within ``interference_m`` of
  it transmits at any moment of the frame, or when it transmits itself (half
  duplex). The link's loss model applies on top (``loss``), then latency/jitter.
- *Unicast*: acknowledged. On success the receiver's ACK follows after SIFS and
  the sender's carrier-sense neighbours defer until it ends (the NAV of the data
  frame); the contention window resets. On a collision or loss the window doubles
  (``CW ← min(2·CW + 1, cw_max)``) and the frame is retried; after
  ``retry_limit`` retransmissions it is dropped (``retry_limit``).
- *Broadcast*: unacknowledged, sent once at ``cw_min``; every receiver succeeds or
  fails on its own.

Simplifications (see docs/network.md): no capture effect, ACKs are never lost and
do not interfere, the ACK timeout equals DIFS (a failed sender rejoins the
contention with the others), no EIFS, no RTS/CTS, no post-backoff (a frame
arriving at an idle node still draws a backoff), carrier sense and interference
are hard distance thresholds with sets recomputed every ``update_period`` s.

Cost: no SimPy process per packet. Contending nodes are kept in a heap of their
would-be start times with one pending wake-up for the earliest; a transmission
costs one event at its start (shared by nodes starting together), one at the end
of its data, one at the end of its ACK, plus the arrival events.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable
from functools import partial
from typing import Any

import numpy as np
import simpy

from analysis.communication import jsonable
from simnet.network.config import NetworkConfig
from simnet.network.connectivity import Connectivity
from simnet.network.draws import DrawStream
from simnet.network.interface import Tx
from simnet.network.links import Link
from simnet.network.medium_config import SharedMedium
from simnet.network.model import PacketNetwork, fifo_delay
from simnet.network.rangelinks import pairs_within

PositionsFn = Callable[[float], np.ndarray]
_INF = float("inf")
_EPS = 1e-12
IDLE, CONTEND, TX = 0, 1, 2


#: One reception in progress: a one-element list, ``[True]`` once anything interferes.
_Rx = list[bool]


class _Air:
    """One frame on the channel."""

    __slots__ = ("cs", "intf", "rx", "sender", "start", "tx")

    def __init__(
        self,
        tx: Tx,
        sender: int,
        start: float,
        cs: list[int],
        intf: list[int],
        rx: list[tuple[Link, int, int, _Rx]],
    ) -> None:
        self.tx, self.sender, self.start = tx, sender, start
        self.cs, self.intf, self.rx = cs, intf, rx


class SharedMediumNetwork(PacketNetwork):
    """:class:`PacketNetwork` whose nodes share one CSMA/CA channel.

    Parameters
    ----------
    env, cfg, nodes, conn, gossip_draws
        As :class:`PacketNetwork`; ``cfg.medium`` is a :class:`SharedMedium`.
    mac_draws : DrawStream
        Backoff draws.
    positions : callable
        ``positions(t) -> (n, 3)`` node positions, m (only used with finite ranges).
    """

    def __init__(
        self,
        env: simpy.Environment,
        cfg: NetworkConfig,
        nodes: list[str],
        conn: Connectivity,
        gossip_draws: DrawStream,
        mac_draws: DrawStream,
        positions: PositionsFn,
    ) -> None:
        super().__init__(env, cfg, nodes, conn, gossip_draws)
        med = cfg.medium
        assert isinstance(med, SharedMedium)
        self.medium = med
        self._shared = False  # every send goes through _submit (the MAC queue)
        self.records.with_attempts = True
        self._draws, self._positions = mac_draws, positions
        n = len(nodes)
        self._byte_time = 8.0 / med.rate_bps
        self._slot, self._difs, self._sifs = med.slot_s, med.difs, med.sifs_s
        self._ack_time = med.phy_header_s + med.ack_bytes * self._byte_time
        self._cur: list[Tx | None] = [None] * n
        self._state = [IDLE] * n
        self._busy = [0] * n
        self._idle_since = [0.0] * n
        self._ready = [0.0] * n
        self._origin = [0.0] * n
        self._count = [0] * n
        self._cw = [med.cw_min] * n
        self._retries = [0] * n
        self._ver = [0] * n
        self._onair = [False] * n
        self._rx_active: list[list[_Rx]] = [[] for _ in range(n)]
        self._intf_count = [0] * n
        self._heap: list[tuple[float, int, int]] = []
        self._wake_at = _INF
        self._busy_start = [0.0] * n
        self.busy_time = [0.0] * n
        self.airtime = [0.0] * n
        self.rx_total = [0] * n
        self.rx_collided = [0] * n
        self.mac = {"attempts": 0, "retries": 0, "collisions": 0, "retry_limit": 0}
        unbounded = med.carrier_sense_m is None or med.interference_m is None
        others = [[j for j in range(n) if j != i] for i in range(n)] if unbounded else []
        # per node, the other nodes it senses / whose receptions it disturbs
        self._cs: list[list[int]] = others
        self._intf: list[list[int]] = others
        if med.carrier_sense_m is not None or med.interference_m is not None:
            self.drivers.insert(0, self._start_sets)

    # --- carrier-sense and interference sets -----------------------------------------------

    def _start_sets(self) -> None:
        self._update_sets()
        self.env.timeout(self.medium.update_period).callbacks.append(self._tick_sets)

    def _tick_sets(self, _ev: simpy.Event) -> None:
        self._update_sets()
        self.env.timeout(self.medium.update_period).callbacks.append(self._tick_sets)

    def _update_sets(self) -> None:
        pos = np.asarray(self._positions(float(self.env.now)), dtype=np.float64)
        n = len(pos)
        med = self.medium
        cs_m, intf_m = med.carrier_sense_m, med.interference_m
        intf = None if intf_m is None else _neighbour_lists(pos, intf_m)
        if cs_m is not None:
            self._cs = intf if cs_m == intf_m and intf is not None else _neighbour_lists(pos, cs_m)
        if intf is not None:
            self._intf = intf
        assert len(self._cs) == len(self._intf) == n

    # --- queueing and contention -----------------------------------------------------------

    def _submit(self, tx: Tx) -> None:
        i = tx.via
        if not self._up[i]:
            self._record_unsent(tx, "node_down")
            return
        if self._cur[i] is None:
            self._start_frame(i, tx, float(self.env.now))
            return
        for dropped in self._tr[i].admit(tx):
            self._record_unsent(dropped, "queue")

    def _start_frame(self, i: int, tx: Tx, now: float) -> None:
        med = self.medium
        self._cur[i] = tx
        self._retries[i] = 0
        self._cw[i] = med.cw_min
        self._contend(i, now)

    def _contend(self, i: int, now: float) -> None:
        self._count[i] = int(self._draws.uniform() * (self._cw[i] + 1))
        self._ready[i] = now
        self._state[i] = CONTEND
        if self._busy[i] == 0:
            self._schedule(i)

    def _next_frame(self, i: int, now: float) -> None:
        self._cur[i] = None
        self._state[i] = IDLE
        q = self._tr[i]
        if q.queue and self._up[i]:
            self._start_frame(i, q.pop(), now)

    def _schedule(self, i: int) -> None:
        origin = max(self._idle_since[i] + self._difs, self._ready[i])
        self._origin[i] = origin
        t = origin + self._count[i] * self._slot
        self._ver[i] += 1
        heapq.heappush(self._heap, (t, self._ver[i], i))
        if t < self._wake_at:
            self._set_wake(t)

    def _set_wake(self, t: float) -> None:
        self._wake_at = t
        ev = self.env.timeout(max(t - self.env.now, 0.0))
        ev.callbacks.append(partial(self._wake, t))

    def _freeze(self, j: int, now: float) -> None:
        """The channel turns busy for the contending node ``j`` at ``now``."""
        origin = self._origin[j]
        if now > origin:
            done = int((now - origin) / self._slot + 1e-9)
            self._count[j] = max(self._count[j] - done, 0)
        self._ver[j] += 1  # its heap entry is stale

    def _wake(self, t: float, _ev: simpy.Event) -> None:
        if t != self._wake_at:
            return  # superseded by an earlier wake-up
        self._wake_at = _INF
        now = float(self.env.now)
        heap, ver, state, busy = self._heap, self._ver, self._state, self._busy
        starters = []
        while heap and heap[0][0] <= now + _EPS:
            _t, v, i = heapq.heappop(heap)
            if v == ver[i] and state[i] == CONTEND and busy[i] == 0:
                state[i] = TX
                starters.append(i)
        for i in starters:
            self._begin(i, now)
        while heap and heap[0][1] != ver[heap[0][2]]:
            heapq.heappop(heap)
        if heap and heap[0][0] < self._wake_at:
            self._set_wake(heap[0][0])

    # --- transmission ----------------------------------------------------------------------

    def _begin(self, i: int, now: float) -> None:
        tx = self._cur[i]
        assert tx is not None
        msg = tx.msg
        if now > msg.expires:
            self._record_unsent(tx, "ttl")
            self._next_frame(i, now)
            return
        conn = self.conn
        if tx.dst >= 0:
            lk = conn.links.get((i, tx.dst))
            if lk is None or not conn.usable(lk):
                self._link_unavailable(tx)
                self._next_frame(i, now)
                return
            links = [lk]
        else:
            links = conn.usable_out(i)
        names = self.nodes
        records = self.records
        if tx.row >= 0 and records.tx[tx.row] >= 0:  # a retransmission
            records.attempts[tx.row] += 1
            self.mac["retries"] += 1
            first = tx.row
        else:
            txid = self._next_tx
            self._next_tx += 1
            if tx.row >= 0:  # a held unicast going on air
                records.tx[tx.row] = txid
                first = tx.row
            else:
                meta = (
                    msg.id,
                    names[msg.origin],
                    msg.kind,
                    msg.size,
                    tx.hops,
                    msg.sent_at,
                    names[i],
                )
                first = records.add_many(meta, [names[lk.dst] for lk in links], txid)
                if tx.dst >= 0:
                    tx.row = first
        if not links:
            self.stats["silent_transmissions"] += 1
        self.mac["attempts"] += 1
        onair, intf_count, rx_active = self._onair, self._intf_count, self._rx_active
        rx = [
            (lk, row, lk.epoch, [onair[lk.dst] or intf_count[lk.dst] > 0])
            for row, lk in enumerate(links, first)
        ]
        for old in rx_active[i]:  # half duplex: what i was receiving is lost
            old[0] = True
        intf = self._intf[i]
        for r in intf:
            intf_count[r] += 1
            if rx_active[r]:
                for old in rx_active[r]:
                    old[0] = True
        for lk, _row, _epoch, reception in rx:
            rx_active[lk.dst].append(reception)
        cs = self._cs[i]
        busy, state, busy_start = self._busy, self._state, self._busy_start
        for j in cs:
            b = busy[j] = busy[j] + 1
            if b == 1:
                busy_start[j] = now
                if state[j] == CONTEND:
                    self._freeze(j, now)
        b = busy[i] = busy[i] + 1  # a sender senses its own frame
        if b == 1:
            busy_start[i] = now
        onair[i] = True
        nfrag = msg.nfrag
        airtime = nfrag * self.medium.phy_header_s + msg.size * self._byte_time
        airtime += (nfrag - 1) * self._sifs
        self.airtime[i] += airtime
        air = _Air(tx, i, now, cs, intf, rx)
        self.env.timeout(airtime).callbacks.append(partial(self._data_end, air))

    def _data_end(self, air: _Air, _ev: simpy.Event) -> None:
        now = float(self.env.now)
        i, tx = air.sender, air.tx
        self._onair[i] = False
        intf_count, rx_active = self._intf_count, self._rx_active
        for r in air.intf:
            intf_count[r] -= 1
        dropped = self.records.dropped_reason
        msg = tx.msg
        frag_dt = (now - air.start) / msg.nfrag
        groups: dict[float, list[tuple[Link, int, int]]] = {}
        ok = False
        rx_total, rx_collided = self.rx_total, self.rx_collided
        for lk, row, epoch, reception in air.rx:
            r = lk.dst
            active = rx_active[r]
            for k, cell in enumerate(active):  # by identity: equal cells are different receptions
                if cell is reception:
                    del active[k]
                    break
            rx_total[r] += 1
            if reception[0]:
                rx_collided[r] += 1
                self.mac["collisions"] += 1
                dropped[row] = "collision"
                continue
            loss = lk.loss
            if loss is not None and loss.lost(air.start, frag_dt, msg.nfrag):
                dropped[row] = "loss"
                continue
            if not self._up[r]:
                dropped[row] = "node_down"  # a crashed receiver sends no ACK either
                continue
            ok = True
            delay = lk.latency if lk.delay is None else lk.delay()
            if lk.fifo:
                if now + delay < lk.last_arrival:
                    delay = fifo_delay(now, lk.last_arrival)
                lk.last_arrival = now + delay
            groups.setdefault(delay, []).append((lk, row, epoch))
        timeout, arrive = self.env.timeout, self._arrive
        for delay, group in groups.items():
            timeout(delay).callbacks.append(partial(arrive, tx, group))
        if tx.dst < 0:
            self._next_frame(i, now)
            self._release(air, now)
        elif ok:
            end = now + self._sifs + self._ack_time
            self.env.timeout(end - now).callbacks.append(partial(self._ack_end, air))
        else:
            self._failed(i, tx, now)
            self._release(air, now)

    def _ack_end(self, air: _Air, _ev: simpy.Event) -> None:
        now = float(self.env.now)
        self._next_frame(air.sender, now)
        self._release(air, now)

    def _failed(self, i: int, tx: Tx, now: float) -> None:
        """A unicast was not acknowledged: retry with a doubled window, or drop it."""
        med = self.medium
        if not self._up[i]:
            self.records.dropped_reason[tx.row] = "node_down"
            self._next_frame(i, now)
            return
        self._retries[i] += 1
        if self._retries[i] > med.retry_limit:
            self.records.dropped_reason[tx.row] = "retry_limit"
            self.mac["retry_limit"] += 1
            self._next_frame(i, now)
            return
        self.records.dropped_reason[tx.row] = ""  # not final: it is retried
        self._cw[i] = min(2 * self._cw[i] + 1, med.cw_max)
        self._contend(i, now)

    def _release(self, air: _Air, now: float) -> None:
        """The frame (and its ACK) is over: its carrier-sense set may count down again."""
        busy, state, idle_since = self._busy, self._state, self._idle_since
        busy_time, busy_start = self.busy_time, self._busy_start
        for j in [*air.cs, air.sender]:
            b = busy[j] = busy[j] - 1
            if b == 0:
                idle_since[j] = now
                busy_time[j] += now - busy_start[j]
                if state[j] == CONTEND:
                    self._schedule(j)

    # --- crashes and the end of the run ----------------------------------------------------

    def _drop_queues_of(self, node: int) -> None:
        super()._drop_queues_of(node)
        tx = self._cur[node]
        if tx is not None and self._state[node] == CONTEND:
            self._record_unsent(tx, "node_down")
            self._cur[node] = None
            self._state[node] = IDLE
            self._ver[node] += 1

    def finish(self) -> None:
        if self.finished:
            return
        now = float(self.env.now)
        for i, tx in enumerate(self._cur):
            if tx is not None and self._state[i] == CONTEND and tx.row < 0:
                self._record_unsent(tx, "")
        for i, b in enumerate(self._busy):
            if b > 0:
                self.busy_time[i] += now - self._busy_start[i]
                self._busy_start[i] = now
        super().finish()

    def summary(self) -> dict[str, Any]:
        out = super().summary()
        duration = float(self.env.now)
        names = self.nodes
        scale = 1.0 / duration if duration > 0 else float("nan")
        util = {n: self.busy_time[k] * scale for k, n in enumerate(names)}
        share = {n: self.airtime[k] * scale for k, n in enumerate(names)}
        coll = {
            n: (self.rx_collided[k] / self.rx_total[k] if self.rx_total[k] else None)
            for k, n in enumerate(names)
        }
        out["medium"] = {
            **self.mac,
            "utilisation": util,
            "utilisation_mean": float(np.mean(list(util.values()))) if util else None,
            "airtime_share": share,
            "collision_rate": coll,
        }
        return jsonable(out)


def _neighbour_lists(pos: np.ndarray, radius: float) -> list[list[int]]:
    """Per node, the other nodes within ``radius`` m, ascending."""
    n = len(pos)
    codes = pairs_within(pos, radius)
    i, j = np.divmod(codes, n)
    a = np.concatenate([i, j])
    b = np.concatenate([j, i])
    order = np.lexsort((b, a))
    a, b = a[order], b[order]
    cuts = np.searchsorted(a, np.arange(n + 1))
    flat = b.tolist()
    return [flat[cuts[k] : cuts[k + 1]] for k in range(n)]
