"""Build a network standalone on a fresh SimPy clock, with recording handlers."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import simpy

from simnet.network.base import Delivery
from simnet.network.config import NetworkConfig
from simnet.network.factory import build_network
from simnet.network.model import PacketNetwork
from simnet.rng import RngFactory


@dataclass
class Harness:
    """A network, its clock and every delivery each node's handler saw."""

    env: simpy.Environment
    net: PacketNetwork
    inbox: dict[str, list[Delivery]] = field(default_factory=dict)
    states: list[tuple[float, str, bool]] = field(default_factory=list)

    def frame(self) -> pd.DataFrame:
        """The messages table so far."""
        return self.net.records_frame()

    def every(
        self, period: float, fn: Callable[[], Any], start: float = 0.0, until: float | None = None
    ) -> None:
        """Call ``fn()`` at ``start + k·period`` for k = 0, 1, … while before ``until``."""
        count = None if until is None else max(0, math.ceil((until - start) / period - 1e-9))

        def proc():  # type: ignore[no-untyped-def]
            k = 0
            while count is None or k < count:
                t = start + k * period
                if t > self.env.now:
                    yield self.env.timeout(t - self.env.now)
                fn()
                k += 1

        self.env.process(proc())


def harness(
    cfg: dict[str, Any],
    nodes: list[str],
    seed: int = 1,
    positions: Callable[[str, float], np.ndarray] | None = None,
    base_dir: Path = Path("."),
) -> Harness:
    """Validate ``cfg`` as the ``network`` section, build it and attach recorders."""
    env = simpy.Environment()
    config = NetworkConfig.model_validate(cfg)
    pos = positions or (lambda _n, _t: np.zeros(3))
    net = build_network(env, config, nodes, RngFactory(seed), pos, base_dir)
    assert isinstance(net, PacketNetwork)
    h = Harness(env, net, {n: [] for n in nodes})
    for n in nodes:
        net.attach(n, h.inbox[n].append)
    net.on_node_state(lambda node, up: h.states.append((float(env.now), node, up)))
    net.start()
    return h
