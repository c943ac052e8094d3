"""Global labels: smallest-key representatives, order independence, cannot-link."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest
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
    graph = (
        nx.connected_watts_strogatz_graph(n_nodes, min(2, n_nodes - 1), 0.5, seed=seed)
        if n_nodes > 2
        else nx.path_graph(n_nodes)
    )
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


@settings(max_examples=80, deadline=None)
@given(
    n_keys=st.integers(3, 14),
    n_links=st.integers(1, 30),
    seed=st.integers(0, 2**31 - 1),
)
def test_conflicting_evidence_in_any_order_gives_identical_labels(
    n_keys: int, n_links: int, seed: int
) -> None:
    """Competing unions (two co-existing tracks of one node, both matched to one remote
    track) are decided by the evidence, not by which arrived first."""
    rng = np.random.default_rng(seed)
    keys = [(int(rng.integers(0, 3)), int(k)) for k in range(n_keys)]
    life = {k: tuple(sorted(rng.uniform(0, 10, 2))) for k in keys}
    links = []
    for _ in range(n_links):
        i, j = rng.choice(n_keys, 2, replace=False)
        cost = float(rng.choice([rng.uniform(0, 1), np.inf]))
        links.append(("union", keys[i], keys[j], cost))
    events = links + [("life", k, *life[k]) for k in keys]
    results = []
    for _ in range(4):
        lab = GlobalLabels()
        for e in (events[i] for i in rng.permutation(len(events))):
            if e[0] == "union":
                lab.union(e[1], e[2], e[3])
            else:
                lab.note_lifetime(e[1], e[2], e[3])
        results.append(({k: lab.find(k) for k in keys}, lab.refused))
    assert all(r == results[0] for r in results[1:])
    # every resolved set is free of co-existing tracks of one node
    lab_sets: dict = {}
    for k, rep in results[0][0].items():
        lab_sets.setdefault(rep, []).append(k)
    for members in lab_sets.values():
        for a in members:
            for b in members:
                if a < b and a[0] == b[0]:
                    assert min(life[a][1], life[b][1]) < max(life[a][0], life[b][0])


def test_the_cheaper_of_two_competing_matches_wins_whatever_the_order() -> None:
    for order in ((0, 1), (1, 0)):
        lab = GlobalLabels()
        lab.note_lifetime((0, 1), 0.0, 10.0)
        lab.note_lifetime((0, 2), 5.0, 12.0)  # co-exists with (0, 1): two people
        matches = [((0, 1), (1, 7), 0.4), ((0, 2), (1, 7), 0.2)]
        for i in order:
            lab.union(*matches[i])
        assert lab.find((1, 7)) == (0, 2) and lab.find((0, 1)) == (0, 1)
        assert lab.refused == 1


def test_a_lifetime_learnt_later_undoes_a_union_it_forbids() -> None:
    lab = GlobalLabels()
    lab.union((0, 1), (1, 7), 0.3)
    lab.union((0, 2), (1, 7), 0.5)
    assert lab.find((0, 2)) == (0, 1)  # no lifetimes yet: nothing forbids it
    lab.note_lifetime((0, 1), 0.0, 10.0)
    lab.note_lifetime((0, 2), 5.0, 12.0)
    assert lab.find((0, 2)) == (0, 2) and lab.find((1, 7)) == (0, 1)


def _competing(
    lives: dict[tuple, tuple[float, float]], links: list[tuple], cost: float, arrival: int
) -> GlobalLabels:
    """Labels of ``links`` (all at ``cost``, arriving rotated by ``arrival``) with ``lives``."""
    lab = GlobalLabels()
    for key, (first, last) in lives.items():
        lab.note_lifetime(key, first, last)
    for a, b in links[arrival:] + links[:arrival]:
        lab.add_link(a, b, cost)
    return lab


@pytest.mark.parametrize("arrival", [0, 1])
def test_equal_costs_are_ordered_by_the_keys(arrival: int) -> None:
    """Two remote links (no cost) from one key to two co-existing tracks of one node:
    the link to the smaller key comes first in the order and wins, in either arrival
    order; the same with equal own costs and the other key shared."""
    for cost in (math.inf, 0.4):
        # (1, 8) co-exists with (1, 3): (0, 5) can join only one of them
        lives = {(1, 3): (0.0, 10.0), (1, 8): (5.0, 12.0)}
        lab = _competing(lives, [((0, 5), (1, 8)), ((0, 5), (1, 3))], cost, arrival)
        assert lab.find((0, 5)) == (0, 5) and lab.members((0, 5)) == [(0, 5), (1, 3)]
        assert lab.find((1, 8)) == (1, 8) and lab.refused == 1
        lives = {(0, 3): (0.0, 10.0), (0, 8): (5.0, 12.0)}  # (0, 8) co-exists with (0, 3)
        lab = _competing(lives, [((0, 8), (2, 5)), ((0, 3), (2, 5))], cost, arrival)
        assert lab.members((2, 5)) == [(0, 3), (2, 5)] and lab.refused == 1


@pytest.mark.parametrize("cost", [math.inf, 0.4])
def test_a_tie_with_a_link_already_in_the_resolved_order(cost: float) -> None:
    """The same tie as above, but the first link is already part of a resolved order when
    the second, conflicting one arrives (an unrelated conflict forced that resolution): the
    link to the smaller key still comes first and wins."""
    lab = _competing({(1, 3): (0.0, 10.0), (1, 8): (5.0, 12.0)}, [((0, 5), (1, 8))], cost, 0)
    lab.note_lifetime((3, 1), 0.0, 10.0)
    lab.note_lifetime((3, 2), 5.0, 12.0)  # co-exists with (3, 1)
    lab.add_link((2, 1), (3, 1), 0.1)
    lab.add_link((2, 1), (3, 2), 0.2)  # conflicts: resolved at the next read
    assert lab.members((2, 1)) == [(2, 1), (3, 1)] and lab.refused == 1
    assert lab.members((0, 5)) == [(0, 5), (1, 8)]
    lab.add_link((0, 5), (1, 3), cost)  # conflicts with the set of (0, 5) and (1, 8)
    assert lab.members((0, 5)) == [(0, 5), (1, 3)] and lab.find((1, 8)) == (1, 8)
    assert lab.refused == 2
