"""Static topologies: edge sets of every kind."""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import numpy as np
import pytest

from simnet.errors import InputError
from simnet.network.config import NetworkConfig
from simnet.network.topology import static_edges

NODES = [f"n{i}" for i in range(7)]


def _edges(topo: dict, nodes: list[str] = NODES, seed: int = 0, base: Path = Path(".")) -> set:
    cfg = NetworkConfig.model_validate({"topology": topo}).topology
    return set(static_edges(cfg, nodes, np.random.default_rng(seed), base))


def _und(pairs: list[tuple[int, int]]) -> set:
    return {(a, b) for a, b in pairs} | {(b, a) for a, b in pairs}


def test_regular_kinds() -> None:
    n = len(NODES)
    assert _edges({"kind": "full"}) == {(a, b) for a in range(n) for b in range(n) if a != b}
    assert _edges({"kind": "line"}) == _und([(i, i + 1) for i in range(n - 1)])
    assert _edges({"kind": "ring"}) == _und([(i, (i + 1) % n) for i in range(n)])
    assert _edges({"kind": "star"}) == _und([(0, i) for i in range(1, n)])
    assert _edges({"kind": "star", "center": "n3"}) == _und([(3, i) for i in range(n) if i != 3])


def test_grid_row_major_with_partial_last_row() -> None:
    # 7 nodes in 3 rows -> 3 columns: n0 n1 n2 / n3 n4 n5 / n6
    expected = _und([(0, 1), (1, 2), (3, 4), (4, 5), (0, 3), (1, 4), (2, 5), (3, 6)])
    assert _edges({"kind": "grid", "rows": 3}) == expected


def test_random_graphs_are_seeded_and_connected_on_request() -> None:
    rgg = {"kind": "random_geometric", "radius": 0.5}
    assert _edges(rgg, seed=1) == _edges(rgg, seed=1)
    assert _edges(rgg, seed=1) != _edges(rgg, seed=2)
    er = {"kind": "erdos_renyi", "p": 0.3, "connected": True}
    for seed in range(5):
        g = nx.Graph(list(_edges(er, seed=seed)))
        assert g.number_of_nodes() == len(NODES) and nx.is_connected(g)


def test_explicit_edges_directed_and_not() -> None:
    edges = [["n0", "n1"], ["n2", "n0"]]
    assert _edges({"kind": "edges", "edges": edges}) == _und([(0, 1), (2, 0)])
    assert _edges({"kind": "edges", "edges": edges, "directed": True}) == {(0, 1), (2, 0)}


def test_graph_files(tmp_path: Path) -> None:
    g = nx.Graph([("n0", "n4"), ("n4", "n5")])
    nx.write_graphml(g, tmp_path / "g.graphml")
    (tmp_path / "g.txt").write_text("n0 n4  # a comment\n\nn4 n5 {'weight': 2}\n")
    expected = _und([(0, 4), (4, 5)])
    graphml = {"kind": "file", "path": "g.graphml", "format": "graphml"}
    assert _edges(graphml, base=tmp_path) == expected
    assert _edges({"kind": "file", "path": "g.txt"}, base=tmp_path) == expected


@pytest.mark.parametrize("kind", ["full", "ring", "line", "star"])
def test_tiny_networks(kind: str) -> None:
    assert _edges({"kind": kind}, ["only"]) == set()
    assert _edges({"kind": kind}, ["a", "b"]) == {(0, 1), (1, 0)}


def test_periodic_grid_is_a_torus() -> None:
    edges = _edges({"kind": "grid", "rows": 3, "periodic": True}, nodes=[f"n{i}" for i in range(9)])
    g = nx.Graph(list(edges))
    assert g.number_of_edges() == 18 and all(d == 4 for _, d in g.degree())
    assert (0, 2) in edges and (0, 6) in edges  # the wrap-around links


@pytest.mark.parametrize("rows", [1, 2])
def test_periodic_grid_too_thin_for_a_torus_is_refused(rows: int) -> None:
    with pytest.raises(InputError) as err:
        _edges({"kind": "grid", "rows": rows, "periodic": True})
    assert err.value.key == "network.topology.periodic"
    assert "use kind: ring" in str(err.value)
