"""Global labels: smallest-key representatives, order independence, cannot-link."""

from __future__ import annotations

import networkx as nx
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from simnet.fusion.labels import GlobalLabels, global_to_key, key_to_global


def test_representative_is_the_smallest_key() -> None:
    lab = GlobalLabels()
    lab.union((2, 5), (1, 9))
    lab.union((1, 9), (0, 30))
    assert lab.find((2, 5)) == (0, 30)
    assert lab.global_id(2, 5) == 30
    assert lab.members((1, 9)) == [(0, 30), (1, 9), (2, 5)]
    assert global_to_key(key_to_global((3, 17))) == (3, 17)


def test_cannot_link_refuses_coexisting_tracks_of_one_node() -> None:
    lab = GlobalLabels()
    lab.note_lifetime((0, 1), 0.0, 10.0)
    lab.note_lifetime((0, 2), 5.0, 12.0)  # alive at the same time as (0, 1)
    lab.note_lifetime((0, 3), 20.0, 30.0)  # later: may be the same person again
    assert lab.union((0, 1), (1, 7)) == (0, 1)
    assert lab.union((0, 2), (1, 7)) is None  # would join (0,1) and (0,2)
    assert lab.refused == 1
    assert lab.union((0, 3), (1, 7)) == (0, 1)


def _flood_orders(graph: nx.Graph, origin: int, rng: np.random.Generator) -> dict[int, float]:
    """Arrival time at every node of a message flooded from ``origin`` with random delays."""
    delays = {e: rng.uniform(0.1, 1.0) for e in graph.edges}
    weighted = nx.Graph()
    for (a, b), w in delays.items():
        weighted.add_edge(a, b, weight=w)
    return nx.single_source_dijkstra_path_length(weighted, origin)


@settings(max_examples=60, deadline=None)
@given(
    n_nodes=st.integers(2, 6),
    n_people=st.integers(1, 6),
    seed=st.integers(0, 2**31 - 1),
)
def test_same_evidence_in_any_order_gives_identical_labels(
    n_nodes: int, n_people: int, seed: int
) -> None:
    rng = np.random.default_rng(seed)
    graph = nx.connected_watts_strogatz_graph(n_nodes, min(2, n_nodes - 1), 0.5, seed=seed) \
        if n_nodes > 2 else nx.path_graph(n_nodes)
    # each person has one track on a random subset of nodes; track ids are arbitrary
    tracks = {}
    for p in range(n_people):
        nodes = rng.choice(n_nodes, size=rng.integers(1, n_nodes + 1), replace=False)
        tracks[p] = [(int(n), int(rng.integers(1, 50)) * 10 + p) for n in nodes]
    # the matches each node discovered: pairs between its own track and another node's
    messages = []  # (sender, [(own key, other key)])
    for keys in tracks.values():
        for i in range(1, len(keys)):
            a, b = keys[i - 1], keys[i]
            messages.append((a[0], [(a, b)]))
    labels = [GlobalLabels() for _ in range(n_nodes)]
    for node in range(n_nodes):
        arrivals = []
        for m, (sender, pairs) in enumerate(messages):
            t = _flood_orders(graph, sender, rng)[node]
            arrivals.append((t, m, pairs))
        for _, _, pairs in sorted(arrivals):
            for a, b in pairs:
                labels[node].union(a, b)
    keys = [k for ks in tracks.values() for k in ks]
    reference = [labels[0].find(k) for k in keys]
    for lab in labels[1:]:
        assert [lab.find(k) for k in keys] == reference
    for ks in tracks.values():  # one label per person, the smallest of its keys
        assert {labels[0].find(k) for k in ks} == {min(ks)}
