"""The network interface the engine talks to.

A network is built on the run's ``simpy.Environment``. Nodes ``send`` encoded
payloads; the network calls the receiving node's handler at delivery time. Every
attempt (one row per source → receiving-node pair) is recorded as a
:class:`MessageRecord` for the ``messages`` table.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

DROP_REASONS = ("loss", "buffer", "link_down", "ttl", "node_down")


@dataclass(frozen=True)
class Delivery:
    """A payload arriving at ``dst``.

    Attributes
    ----------
    msg_id : int
        Message id (shared by all copies of one broadcast / flood).
    src : str
        Originating node.
    dst : str
        Receiving node.
    kind : str
        ``gallery``, ``detections`` or ``control``.
    payload : bytes
        The encoded message.
    sent_at : float
        Time the originator sent it, s.
    delivered_at : float
        Time of arrival, s.
    hops : int
        Links traversed (1 = direct neighbour).
    """

    msg_id: int
    src: str
    dst: str
    kind: str
    payload: bytes
    sent_at: float
    delivered_at: float
    hops: int


@dataclass
class MessageRecord:
    """One row of the ``messages`` table (see the run-output format).

    ``src`` is the originating node; ``via`` the node that transmitted this copy
    (``src`` on the first hop) and ``tx`` the transmission it was part of (rows of
    one broadcast share it; -1 if never put on air), so bytes on air can be counted
    once per transmission.
    """

    id: int
    src: str
    dst: str
    kind: str
    bytes: int
    hops: int
    sent_at: float
    delivered_at: float = float("nan")
    dropped_reason: str = ""
    via: str = ""
    tx: int = -1


Handler = Callable[[Delivery], None]
PositionFn = Callable[[str, float], np.ndarray]
NodeStateCallback = Callable[[str, bool], None]


class Network(ABC):
    """Base class of network models.

    Parameters
    ----------
    env : simpy.Environment
        The run's clock (simulated seconds).
    nodes : list of str
        Node ids (= sensor ids), in scenario order.
    """

    def __init__(self, env, nodes: list[str]) -> None:  # type: ignore[no-untyped-def]
        self.env = env
        self.nodes = list(nodes)
        self.handlers: dict[str, Handler] = {}
        self.records: list[MessageRecord] = []
        self.up: dict[str, bool] = dict.fromkeys(self.nodes, True)
        self._next_id = 0
        self._state_callbacks: list[NodeStateCallback] = []
        #: State other layers keep per network (e.g. the bundle log of delay-tolerant fusion).
        self.extras: dict[str, Any] = {}
        #: ``(key, fn)``: ``fn()`` is added to :meth:`summary` under ``key``.
        self.summary_hooks: list[tuple[str, Callable[[], Any]]] = []

    def attach(self, node: str, handler: Handler) -> None:
        """Register the function called for every payload delivered to ``node``."""
        self.handlers[node] = handler

    def new_message_id(self) -> int:
        self._next_id += 1
        return self._next_id

    def on_node_state(self, callback: NodeStateCallback) -> None:
        """Register ``callback(node, up)``, called whenever a node crashes or recovers."""
        self._state_callbacks.append(callback)

    def set_node_up(self, node: str, up: bool) -> None:
        """Crash (``up=False``) or recover a node: a down node sends, receives and forwards nothing.

        Registered node-state callbacks are called when the state actually changes.
        """
        if self.up[node] == up:
            return
        self.up[node] = up
        for callback in self._state_callbacks:
            callback(node, up)

    def start(self) -> None:  # noqa: B027 - optional hook
        """Start the network's own processes (topology changes); called once before the run."""

    @abstractmethod
    def send(self, src: str, payload: bytes, kind: str, dst: str | None = None) -> int:
        """Send ``payload`` from ``src`` to ``dst``, or broadcast to all neighbours if None.

        Returns the message id.
        """

    @abstractmethod
    def neighbours(self, node: str) -> list[str]:
        """Nodes with a link from ``node`` that is up now."""

    def finish(self) -> None:  # noqa: B027 - optional hook
        """Called once after the run: models record messages still waiting to be sent."""

    def records_frame(self) -> Any:
        """The ``messages`` table (a DataFrame); models with columnar records override this."""
        from simnet.logs import messages_frame

        return messages_frame(list(self.records))

    def summary(self) -> dict[str, float]:
        """Communication figures for ``metrics.json`` (models may add more)."""
        return {}
