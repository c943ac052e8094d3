"""Global labels of one real run do not depend on the order in which the evidence arrived."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from simnet.engine import Simulation
from simnet.fusion.labels import GlobalLabels
from simnet.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]
PLAZA = REPO / "scenarios" / "plaza_overlap.yaml"


def test_permuted_deliveries_of_one_run_give_the_same_labels(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """Record every piece of label evidence node 0 received or found in a plaza run (where
    cannot-link refuses unions), replay it in shuffled orders: identical labels."""
    calls: list[tuple] = []  # type: ignore[type-arg]
    link, note = GlobalLabels.add_link, GlobalLabels.note_lifetime
    watched: list[GlobalLabels] = []

    def rec_link(self, a, b, cost=float("inf")):  # type: ignore[no-untyped-def]
        if self is watched[0]:
            calls.append(("link", a, b, cost))
        return link(self, a, b, cost)

    def rec_note(self, key, first, last):  # type: ignore[no-untyped-def]
        if self is watched[0]:
            calls.append(("life", key, first, last))
        return note(self, key, first, last)

    monkeypatch.setattr(GlobalLabels, "add_link", rec_link)
    monkeypatch.setattr(GlobalLabels, "note_lifetime", rec_note)
    sim = Simulation(load_scenario(PLAZA, ["duration=9"]))
    watched.append(sim.nodes[0].agent.labels)
    sim.run()
    monkeypatch.undo()
    final = sim.nodes[0].agent.labels
    assert final.refused > 0  # the case where first-come unions depended on arrival order
    keys = sorted(final.snapshot())
    expected = [final.find(k) for k in keys]
    assert len(set(expected)) < len(keys)  # and some unions stand
    rng = np.random.default_rng(5)
    for _ in range(3):
        lab = GlobalLabels()
        for i in rng.permutation(len(calls)):
            kind, *args = calls[i]
            (lab.add_link if kind == "link" else lab.note_lifetime)(*args)
        assert [lab.find(k) for k in keys] == expected
        assert lab.refused == final.refused


def _reference(
    links: dict[tuple, float], life: dict[tuple, tuple[float, float]]
) -> dict[tuple, tuple]:
    """The canonical resolution written out from its definition: every link in the order
    (cost, smaller key, larger key), refused when the two sets would hold co-existing
    tracks of one node (final lifetimes)."""
    sets: dict[tuple, list[tuple]] = {}
    rep: dict[tuple, tuple] = {}
    for a, b in links:
        for k in (a, b):
            rep.setdefault(k, k)
            sets.setdefault(k, [k])

    def clash(sa: list[tuple], sb: list[tuple]) -> bool:
        return any(
            x[0] == y[0]
            and x in life
            and y in life
            and min(life[x][1], life[y][1]) >= max(life[x][0], life[y][0])
            for x in sa
            for y in sb
        )

    for a, b in sorted(links, key=lambda link: (links[link], link)):
        ra, rb = rep[a], rep[b]
        if ra == rb or clash(sets[ra], sets[rb]):
            continue
        lo, hi = min(ra, rb), max(ra, rb)
        sets[lo] += sets.pop(hi)
        for k in sets[lo]:
            rep[k] = lo
    return rep


class _Mirror:
    """Labels fed with evidence, beside the evidence itself for :func:`_reference`."""

    def __init__(self) -> None:
        self.lab = GlobalLabels()
        self.links: dict[tuple, float] = {}
        self.life: dict[tuple, tuple[float, float]] = {}

    def lifetime(self, k: tuple, first: float, last: float) -> None:
        self.lab.note_lifetime(k, first, last)
        old = self.life.get(k)
        self.life[k] = (first, last) if old is None else (min(old[0], first), max(old[1], last))

    def link(self, a: tuple, b: tuple, cost: float) -> None:
        self.lab.add_link(a, b, cost)
        self.links[(a, b)] = min(cost, self.links.get((a, b), float("inf")))

    def check(self) -> None:
        """The incremental labels equal the brute-force canonical resolution so far."""
        ref = _reference(self.links, self.life)
        assert {k: self.lab.find(k) for k in ref} == ref


def _random_pair(rng: np.random.Generator, keys: list[tuple]) -> tuple[tuple, tuple]:
    i, j = rng.choice(len(keys), 2, replace=False)
    return min(keys[i], keys[j]), max(keys[i], keys[j])


@pytest.mark.parametrize("seed", range(40))
def test_incremental_labels_equal_the_canonical_resolution(seed: int) -> None:
    """Random evidence (3 nodes, few tracks, repeated links at new costs, remote links,
    lifetimes that grow while links arrive, track id -1 included), read back after every
    step: the incremental labels equal the brute-force canonical resolution so far."""
    rng = np.random.default_rng(seed)
    m = _Mirror()
    keys = [(n, t) for n in range(3) for t in range(-1, 4)]  # -1: unassigned track id
    for _ in range(60):
        if rng.random() < 0.4:
            k = keys[rng.integers(len(keys))]
            t0 = float(rng.integers(0, 20))
            m.lifetime(k, t0, t0 + float(rng.integers(0, 4)))
        else:
            a, b = _random_pair(rng, keys)
            m.link(a, b, float("inf") if rng.random() < 0.3 else float(rng.integers(0, 8)))
        if rng.random() < 0.5:
            m.check()
    m.check()


@pytest.mark.parametrize("seed", range(30))
def test_growing_lifetimes_between_rare_reads_give_the_canonical_resolution(seed: int) -> None:
    """Lifetimes that grow a little at a time (tracks seen again), many links, and reads
    so rare that most lifetime changes land while part of a component awaits resolution:
    the labels still equal the brute-force canonical resolution."""
    rng = np.random.default_rng(1000 + seed)
    m = _Mirror()
    keys = [(n, t) for n in range(4) for t in range(8)]
    for _ in range(300):
        if rng.random() < 0.5:
            k = keys[rng.integers(len(keys))]
            old = m.life.get(k)
            if old is None or rng.random() < 0.1:
                t0 = float(rng.integers(0, 30))
                m.lifetime(k, t0, t0 + float(rng.integers(0, 3)))
            else:
                m.lifetime(k, old[0], old[1] + float(rng.integers(1, 3)))  # seen again
        else:
            a, b = _random_pair(rng, keys)
            m.link(a, b, float("inf") if rng.random() < 0.5 else float(rng.integers(0, 20)))
        if rng.random() < 0.08:
            m.check()
    m.check()


@pytest.mark.parametrize("seed", range(40))
def test_links_learnt_again_at_lower_costs_give_the_canonical_resolution(seed: int) -> None:
    """A small pool of links heard again and again at ever lower costs (each move takes a
    link out of its decided place), with lifetimes and rare reads: the labels still equal
    the brute-force canonical resolution."""
    rng = np.random.default_rng(5000 + seed)
    m = _Mirror()
    keys = [(n, t) for n in range(3) for t in range(4)]
    pool = [tuple(sorted((keys[i], keys[j]))) for i, j in rng.integers(0, len(keys), (14, 2))]
    pool = [p for p in pool if p[0] != p[1]]
    for k in keys:
        t0 = float(rng.integers(0, 12))
        m.lifetime(k, t0, t0 + float(rng.integers(0, 4)))
    for _ in range(150):
        if rng.random() < 0.15:
            k = keys[rng.integers(len(keys))]
            first, last = m.life[k]
            m.lifetime(k, first, last + 1.0)
        else:
            a, b = pool[rng.integers(len(pool))]
            m.link(a, b, float(rng.integers(0, 30)) if rng.random() < 0.9 else float("inf"))
        if rng.random() < 0.1:
            m.check()
    m.check()


@pytest.mark.parametrize("seed", range(20))
def test_tracks_streamed_in_time_give_the_canonical_resolution(seed: int) -> None:
    """Evidence as a run makes it: tracks born and ended over time on four nodes, links
    mostly between tracks alive at once (some to a long-gone track, some remote), so the
    evidence grows into one large component while its sets stay small and most of it is
    untouched by each new link: the labels still equal the brute-force resolution."""
    rng = np.random.default_rng(7000 + seed)
    m = _Mirror()
    live: dict[tuple, float] = {}
    born = dict.fromkeys(range(4), 0)
    for step in range(400):
        t = 0.25 * step
        for n in range(4):
            if rng.random() < 0.15:
                live[(n, born[n])] = t
                m.lifetime((n, born[n]), t, t)
                born[n] += 1
        for k, first in list(live.items()):
            if rng.random() < 0.1:
                del live[k]
            else:
                m.lifetime(k, first, t)
        keys = sorted(live)
        if len(keys) > 2 and rng.random() < 0.8:
            a, b = _random_pair(rng, keys)
            gone = [k for k in m.life if k[0] != a[0] and k not in live]
            if gone and rng.random() < 0.2:
                a, b = sorted((a, gone[rng.integers(len(gone))]))
            m.link(a, b, float(rng.integers(0, 50)) if rng.random() < 0.8 else float("inf"))
        if rng.random() < 0.3:
            m.check()
    m.check()
