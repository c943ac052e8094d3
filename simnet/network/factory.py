"""Build the configured network: ``build_network`` is what the engine calls."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import simpy

from simnet.errors import InputError
from simnet.network.base import Network
from simnet.network.config import LinkOverride, NetworkConfig, referenced_nodes
from simnet.network.connectivity import Connectivity
from simnet.network.csma import SharedMediumNetwork
from simnet.network.draws import DrawStream
from simnet.network.dynamics import FailureDriver, WindowDriver, drive_trace
from simnet.network.links import LinkFactory
from simnet.network.model import PacketNetwork
from simnet.network.rangelinks import RangeDriver
from simnet.network.topology import static_edges
from simnet.network.topology_config import RangeTopology, TraceTopology
from simnet.network.trace import read_one_trace
from simnet.rng import RngFactory

PositionFn = Callable[[str, float], np.ndarray]


def build_network(
    env: simpy.Environment,
    cfg: NetworkConfig,
    nodes: list[str],
    rngs: RngFactory,
    position_fn: PositionFn,
    base_dir: Path,
) -> Network:
    """Build the network of ``nodes`` on ``env`` from the scenario's ``network`` section.

    Parameters
    ----------
    env : simpy.Environment
        The run's clock.
    cfg : NetworkConfig
        The validated ``network`` section.
    nodes : list of str
        Node ids in scenario order.
    rngs : RngFactory
        Streams ``network/loss``, ``network/jitter``, ``network/gossip``,
        ``network/failures``, ``network/topology`` and (shared medium)
        ``network/mac`` are taken from it.
    position_fn : callable
        ``position_fn(node, t) -> (3,)`` platform position, m (range topologies).
    base_dir : Path
        Folder relative file paths (graph files, traces) resolve against.

    Raises
    ------
    InputError
        A node named in ``cfg`` is not in ``nodes``, a file is missing or malformed.
    """
    check_nodes(cfg, nodes)
    index = {name: i for i, name in enumerate(nodes)}
    links = LinkFactory(
        cfg.link,
        _overrides(cfg.links, index),
        DrawStream(rngs("network/jitter")),
        DrawStream(rngs("network/loss")),
    )
    topo = cfg.topology
    dynamic = isinstance(topo, RangeTopology | TraceTopology)
    conn = Connectivity(len(nodes), links, dynamic, lambda: float(env.now))

    last: list = [None, None]  # the range links and the shared channel ask at the same times

    def positions(t: float) -> np.ndarray:
        if last[0] != t:
            last[1] = np.array([position_fn(name, t) for name in nodes], dtype=np.float64)
            last[0] = t
        return last[1]

    net: PacketNetwork
    gossip = DrawStream(rngs("network/gossip"))
    if cfg.medium.kind == "shared":
        mac = DrawStream(rngs("network/mac"))
        net = SharedMediumNetwork(env, cfg, nodes, conn, gossip, mac, positions)
    else:
        net = PacketNetwork(env, cfg, nodes, conn, gossip)
    if isinstance(topo, RangeTopology):
        distance = any(lk.loss.kind == "distance" for lk in [cfg.link, *cfg.links] if lk.loss)
        driver = RangeDriver(env, conn, positions, topo.range_m, topo.period, distance)
        net.drivers.append(driver.start)
        net.range_driver = driver
    elif isinstance(topo, TraceTopology):
        path = topo.path if topo.path.is_absolute() else base_dir / topo.path
        events = read_one_trace(path, nodes, topo.ids, topo.index_base)
        net.drivers.append(lambda: drive_trace(env, conn, events))
    else:
        for i, j in static_edges(topo, nodes, rngs("network/topology"), base_dir):
            conn.set_present(i, j, True)
    for w in cfg.windows:
        pairs = None if w.links is None else _both_ways(w.links, index)
        net.drivers.append(WindowDriver(env, conn, w, pairs).start)
    failures = FailureDriver(env, net, cfg.failures, DrawStream(rngs("network/failures")))
    net.drivers.append(failures.start)
    return net


def check_nodes(cfg: NetworkConfig, nodes: list[str]) -> None:
    """Raise :class:`InputError` (with its key path) for a node id not in ``nodes``."""
    known = set(nodes)
    for key, node in referenced_nodes(cfg):
        if node not in known:
            raise InputError(f"unknown node {node!r}", key=key)


def _overrides(
    links: list[LinkOverride], index: dict[str, int]
) -> dict[tuple[int, int], LinkOverride]:
    out: dict[tuple[int, int], LinkOverride] = {}
    for o in links:
        i, j = index[o.src], index[o.dst]
        out[(i, j)] = o
        if o.symmetric:
            out[(j, i)] = o
    return out


def _both_ways(pairs: list[tuple[str, str]], index: dict[str, int]) -> list[tuple[int, int]]:
    out = []
    for a, b in pairs:
        out += [(index[a], index[b]), (index[b], index[a])]
    return out
