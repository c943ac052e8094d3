"""Static topologies as directed edge lists over node indices (networkx generators)."""

from __future__ import annotations

import math
from pathlib import Path

import networkx as nx
import numpy as np

from simnet.errors import InputError
from simnet.network.topology_config import (
    EdgesTopology,
    ErdosRenyiTopology,
    FileTopology,
    FullTopology,
    GridTopology,
    LineTopology,
    RandomGeometricTopology,
    RingTopology,
    StarTopology,
    TopologyConfig,
)

Edge = tuple[int, int]
_MAX_REDRAWS = 1000


def static_edges(
    cfg: TopologyConfig, nodes: list[str], rng: np.random.Generator, base_dir: Path
) -> list[Edge]:
    """Directed edges ``(src, dst)`` by node index of a static topology.

    Undirected graphs give both directions. Returned sorted, without self-loops.
    """
    n = len(nodes)
    g = _graph(cfg, nodes, rng, base_dir)
    edges: set[Edge] = set()
    for u, v in g.edges():
        if u != v:
            edges.add((u, v))
            if not g.is_directed():
                edges.add((v, u))
    assert all(0 <= u < n and 0 <= v < n for u, v in edges)
    return sorted(edges)


def _graph(
    cfg: TopologyConfig, nodes: list[str], rng: np.random.Generator, base_dir: Path
) -> nx.Graph:
    n = len(nodes)
    index = {name: i for i, name in enumerate(nodes)}
    if isinstance(cfg, FullTopology):
        return nx.complete_graph(n)
    if isinstance(cfg, RingTopology):
        return nx.cycle_graph(n) if n > 2 else nx.path_graph(n)
    if isinstance(cfg, LineTopology):
        return nx.path_graph(n)
    if isinstance(cfg, StarTopology):
        hub = 0 if cfg.center is None else _index(index, cfg.center, "network.topology.center")
        g = nx.empty_graph(n)
        g.add_edges_from((hub, i) for i in range(n) if i != hub)
        return g
    if isinstance(cfg, GridTopology):
        return _grid(n, cfg.rows, cfg.periodic)
    if isinstance(cfg, RandomGeometricTopology | ErdosRenyiTopology):
        return _random_graph(cfg, n, rng)
    if isinstance(cfg, EdgesTopology):
        g = nx.empty_graph(n, create_using=nx.DiGraph if cfg.directed else nx.Graph)
        for i, (a, b) in enumerate(cfg.edges):
            key = f"network.topology.edges[{i}]"
            g.add_edge(_index(index, a, f"{key}[0]"), _index(index, b, f"{key}[1]"))
        return g
    if isinstance(cfg, FileTopology):
        return _read_file(cfg, index, base_dir)
    raise TypeError(f"not a static topology: {cfg.kind}")


def _index(
    index: dict[str, int], name: str, key: str, file: Path | None = None, line: int | None = None
) -> int:
    try:
        return index[name]
    except KeyError:
        raise InputError(f"unknown node {name!r}", file=file, line=line, key=key) from None


def _grid(n: int, rows: int, periodic: bool) -> nx.Graph:
    cols = math.ceil(n / rows) if n else 0
    if periodic and (rows < 3 or cols < 3):
        raise InputError(
            f"a periodic grid (torus) needs at least 3 rows and 3 columns, got {rows} x {cols} "
            f"for {n} nodes; use kind: ring for a cycle",
            key="network.topology.periodic",
        )
    lattice = nx.grid_2d_graph(rows, cols, periodic=periodic)
    g = nx.empty_graph(n)
    for (r1, c1), (r2, c2) in lattice.edges():
        a, b = r1 * cols + c1, r2 * cols + c2
        if a < n and b < n:
            g.add_edge(a, b)
    return g


def _random_graph(
    cfg: RandomGeometricTopology | ErdosRenyiTopology, n: int, rng: np.random.Generator
) -> nx.Graph:
    for _ in range(_MAX_REDRAWS):
        seed = int(rng.integers(2**31 - 1))
        if isinstance(cfg, RandomGeometricTopology):
            g = nx.random_geometric_graph(n, cfg.radius, seed=seed)
        else:
            g = nx.gnp_random_graph(n, cfg.p, seed=seed)
        if not cfg.connected or n == 0 or nx.is_connected(g):
            return g
    raise InputError(
        f"no connected graph in {_MAX_REDRAWS} draws; increase the density",
        key="network.topology.connected",
    )


def _read_file(cfg: FileTopology, index: dict[str, int], base_dir: Path) -> nx.Graph:
    path = cfg.path if cfg.path.is_absolute() else base_dir / cfg.path
    if not path.is_file():
        raise InputError("file not found", file=path, key="network.topology.path")
    g = nx.empty_graph(len(index), create_using=nx.DiGraph if cfg.directed else nx.Graph)
    if cfg.format == "graphml":
        try:
            src = nx.read_graphml(path)
        except Exception as exc:  # networkx raises several types for bad XML
            raise InputError(f"not a GraphML file: {exc}", file=path) from None
        for a, b in src.edges():
            g.add_edge(
                _index(index, str(a), "network.topology.path", path),
                _index(index, str(b), "network.topology.path", path),
            )
        return g
    for lineno, raw in enumerate(path.read_text().splitlines(), start=1):
        text = raw.split("#", 1)[0].strip()
        if not text:
            continue
        parts = text.split()
        if len(parts) < 2:
            raise InputError(f"expected 'a b', got {raw.strip()!r}", file=path, line=lineno)
        g.add_edge(
            _index(index, parts[0], "network.topology.path", path, lineno),
            _index(index, parts[1], "network.topology.path", path, lineno),
        )
    return g
