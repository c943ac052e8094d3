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
