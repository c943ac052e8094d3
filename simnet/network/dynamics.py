"""Drivers that change connectivity on the SimPy clock.

Each driver schedules one timeout per change (a window transition, a trace line,
a failure) or per period (range updates); changes at or before the start time are
applied at once, so the state at t = 0 holds before any node sends.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import simpy

from simnet.network.connectivity import Connectivity
from simnet.network.draws import DrawStream
from simnet.network.failure_config import FailuresConfig
from simnet.network.model import PacketNetwork
from simnet.network.trace import ContactEvent
from simnet.network.window_config import PeriodicWindow, WindowConfig


def at(env: simpy.Environment, t: float, fn: Callable[[], None]) -> None:
    """Call ``fn()`` at time ``t`` s (now if ``t`` is not in the future)."""
    if t <= env.now:
        fn()
    else:
        env.timeout(t - env.now).callbacks.append(lambda _ev: fn())


# --- windows -------------------------------------------------------------------------------


class WindowDriver:
    """Opens and closes the links of one window (or the whole network).

    Parameters
    ----------
    pairs : list of (int, int) or None
        Link directions the window applies to; None = network-wide.
    """

    def __init__(
        self,
        env: simpy.Environment,
        conn: Connectivity,
        cfg: WindowConfig,
        pairs: list[tuple[int, int]] | None,
    ) -> None:
        self.env, self.conn, self.cfg, self.pairs = env, conn, cfg, pairs
        self.closed = False

    def start(self) -> None:
        """Apply the state at the current time and schedule the transitions."""
        now = self.env.now
        if isinstance(self.cfg, PeriodicWindow):
            self._set(self._periodic_open(now))
            self._schedule_periodic(now)
        else:
            self._set(any(a <= now < b for a, b in self.cfg.open))
            for a, b in self.cfg.open:
                if a > now:
                    at(self.env, a, lambda: self._set(True))
                if b > now:
                    at(self.env, b, lambda: self._set(False))

    def _periodic_open(self, t: float) -> bool:
        w = self.cfg
        assert isinstance(w, PeriodicWindow)
        phase = (t - w.offset) % w.period
        return phase < w.open

    def _schedule_periodic(self, now: float) -> None:
        w = self.cfg
        assert isinstance(w, PeriodicWindow)
        if w.open == 0 or w.open == w.period:
            return  # never changes
        k = math.floor((now - w.offset) / w.period)
        start = w.offset + k * w.period
        nxt = start + w.open if self._periodic_open(now) else start + w.period
        if nxt <= now:
            nxt += w.period
        self.env.timeout(nxt - now).callbacks.append(self._tick)

    def _tick(self, _ev: simpy.Event) -> None:
        self._set(self.closed)  # transitions alternate: open if closed
        self._schedule_periodic(self.env.now)

    def _set(self, is_open: bool) -> None:
        if is_open == (not self.closed):
            return
        self.closed = not is_open
        conn = self.conn
        if self.pairs is None:
            conn.close_all() if self.closed else conn.open_all()
            return
        for i, j in self.pairs:
            conn.block(i, j) if self.closed else conn.unblock(i, j)


# --- contact traces ------------------------------------------------------------------------


def drive_trace(env: simpy.Environment, conn: Connectivity, events: list[ContactEvent]) -> None:
    """Schedule every line of a ONE contact trace (both directions of each link)."""

    def apply(e: ContactEvent) -> None:
        conn.set_present(e.a, e.b, e.up)
        conn.set_present(e.b, e.a, e.up)

    for e in events:
        at(env, e.time, lambda e=e: apply(e))


# --- failures ------------------------------------------------------------------------------


class FailureDriver:
    """Schedules node crashes, link failures, partitions and random crashes."""

    def __init__(
        self, env: simpy.Environment, net: PacketNetwork, cfg: FailuresConfig, draws: DrawStream
    ) -> None:
        self.env, self.net, self.cfg, self.draws = env, net, cfg, draws

    def start(self) -> None:
        net, idx = self.net, self.net.index
        for c in self.cfg.nodes:
            self._interval(
                c.at,
                c.until,
                lambda i=idx[c.node]: net.crash(i),
                lambda i=idx[c.node]: net.recover(i),
            )
        for f in self.cfg.links:
            a, b = idx[f.a], idx[f.b]
            pairs = [(a, b)] if f.directed else [(a, b), (b, a)]
            self._interval(
                f.at,
                f.until,
                lambda p=pairs: self._block(p, True),
                lambda p=pairs: self._block(p, False),
            )
        for p in self.cfg.partitions:
            group_of = self._groups(p.groups)
            self._interval(
                p.at,
                p.until,
                lambda g=group_of: net.conn.add_partition(g),
                lambda g=group_of: net.conn.remove_partition(g),
            )
        for r in self.cfg.random:
            names = r.nodes if r.nodes is not None else net.nodes
            for name in names:
                self._random_up(idx[name], r.start, r.mtbf, r.mttr)

    def _interval(
        self, start: float, until: float | None, begin: Callable[[], None], end: Callable[[], None]
    ) -> None:
        at(self.env, start, begin)
        if until is not None:
            at(self.env, until, end)

    def _block(self, pairs: list[tuple[int, int]], down: bool) -> None:
        for i, j in pairs:
            self.net.conn.block(i, j) if down else self.net.conn.unblock(i, j)

    def _groups(self, groups: list[list[str]]) -> list[int]:
        group_of = [len(groups)] * len(self.net.nodes)
        for g, members in enumerate(groups):
            for name in members:
                group_of[self.net.index[name]] = g
        return group_of

    def _random_up(self, node: int, t: float, mtbf: float, mttr: float) -> None:
        crash_at = t + mtbf * self.draws.exponential()

        def crash() -> None:
            self.net.crash(node)
            recover_at = self.env.now + mttr * self.draws.exponential()

            def recover() -> None:
                self.net.recover(node)
                self._random_up(node, self.env.now, mtbf, mttr)

            at(self.env, recover_at, recover)

        at(self.env, crash_at, crash)
