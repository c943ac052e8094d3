"""Transmit queues: a busy-until time and a FIFO of waiting transmissions.

No SimPy process per packet: a transmission that finds the interface idle starts
at once; otherwise it waits in the queue and the interface schedules one wake-up
at its busy-until time.
"""

from __future__ import annotations

from collections import deque
from typing import Literal


class Message:
    """One message (shared by every copy of a broadcast or flood).

    Attributes
    ----------
    id : int
    origin : int
        Index of the sending node.
    kind : str
    payload : bytes
    sent_at : float
        Time the origin sent it, s.
    size : int
        Bytes on air per transmission: payload + header + fragment headers.
    nfrag : int
        Fragments per transmission.
    dst : int
        Final destination index, -1 for a broadcast.
    seen : set of int or None
        Nodes that have received it (duplicate suppression when forwarding).
    expires : float
        Not transmitted after this time, s.
    """

    __slots__ = (
        "__weakref__",  # the network's set of live messages
        "dst",
        "expires",
        "id",
        "kind",
        "nfrag",
        "origin",
        "payload",
        "seen",
        "sent_at",
        "size",
    )

    def __init__(
        self,
        id: int,
        origin: int,
        kind: str,
        payload: bytes,
        sent_at: float,
        size: int,
        nfrag: int,
        dst: int,
        seen: set[int] | None,
        expires: float,
    ) -> None:
        self.id, self.origin, self.kind, self.payload = id, origin, kind, payload
        self.sent_at, self.size, self.nfrag, self.dst = sent_at, size, nfrag, dst
        self.seen, self.expires = seen, expires


class Tx:
    """One transmission of a message by ``via`` to next hop ``dst`` (-1: broadcast)."""

    __slots__ = ("dst", "hops", "msg", "row", "via")

    def __init__(self, msg: Message, via: int, dst: int, hops: int) -> None:
        self.msg, self.via, self.dst, self.hops = msg, via, dst, hops
        self.row = -1  # record row once created (a held unicast), else -1


class Transmitter:
    """A transmit queue with a finite buffer.

    Parameters
    ----------
    buffer_bytes, buffer_messages : int or None
        Capacity of the waiting queue (not counting the message being sent).
    policy : {"drop_tail", "drop_oldest"}
    """

    __slots__ = (
        "buffer_bytes",
        "buffer_messages",
        "busy_until",
        "drop_oldest",
        "queue",
        "queued_bytes",
        "wake_pending",
    )

    def __init__(
        self,
        buffer_bytes: int | None,
        buffer_messages: int | None,
        policy: Literal["drop_tail", "drop_oldest"],
    ) -> None:
        self.buffer_bytes = buffer_bytes
        self.buffer_messages = buffer_messages
        self.drop_oldest = policy == "drop_oldest"
        self.busy_until = float("-inf")
        self.queue: deque[Tx] = deque()
        self.queued_bytes = 0
        self.wake_pending = False

    def _fits(self, extra_bytes: int, extra_messages: int) -> bool:
        b, m = self.buffer_bytes, self.buffer_messages
        return (b is None or self.queued_bytes + extra_bytes <= b) and (
            m is None or len(self.queue) + extra_messages <= m
        )

    def admit(self, tx: Tx) -> list[Tx]:
        """Queue ``tx`` by the buffer policy; returns the transmissions dropped."""
        size = tx.msg.size
        if self._fits(size, 1):
            self.queue.append(tx)
            self.queued_bytes += size
            return []
        if not self.drop_oldest or not self._fits_alone(size):
            return [tx]
        dropped = []
        while not self._fits(size, 1):
            dropped.append(self.pop())
        self.queue.append(tx)
        self.queued_bytes += size
        return dropped

    def _fits_alone(self, size: int) -> bool:
        b, m = self.buffer_bytes, self.buffer_messages
        return (b is None or size <= b) and (m is None or m >= 1)

    def pop(self) -> Tx:
        """Remove and return the oldest waiting transmission."""
        tx = self.queue.popleft()
        self.queued_bytes -= tx.msg.size
        return tx

    def clear(self) -> list[Tx]:
        """Empty the queue (node crash); returns what was waiting."""
        waiting = list(self.queue)
        self.queue.clear()
        self.queued_bytes = 0
        return waiting
