"""The order a sweep hands its runs out in: longest expected first.

With fewer workers than runs, the sweep ends when the last worker finishes. Handing the
longest runs out first (the longest-processing-time rule) leaves the short ones for the
end, where they fill the gaps, so the workers finish close together instead of one
idling while another starts a long run. The order changes nothing in the results: every
run is independent, and the stored and exported tables are sorted by key.

The expected cost of a run is a proxy, used only to order: the camera frames it
simulates (duration × the sum of the sensors' frame rates) times one plus the people in
its world when the world says how many (``world.n_walkers``). Each frame projects,
detects and tracks every person in view, so both factors scale the work; a world that
does not fix its population counts as one. Ties keep the sweep file's order, so the
order is deterministic.
"""

from __future__ import annotations

from collections.abc import Sequence

from simnet.scenario import Scenario
from simnet.sweep.expand import PlannedRun


def expected_cost(scenario: Scenario) -> float:
    """The relative cost of running ``scenario`` (see the module docstring).

    Parameters
    ----------
    scenario : Scenario
        A validated scenario.

    Returns
    -------
    float
        Camera frames × (1 + people), in frame·people; only ratios between runs matter.
    """
    frames = scenario.duration * sum(s.camera.fps for s in scenario.sensors)
    people = getattr(scenario.world, "n_walkers", None)
    return frames * (1.0 + people) if isinstance(people, int) else frames


def longest_first(runs: Sequence[PlannedRun]) -> list[PlannedRun]:
    """``runs`` by decreasing :func:`expected_cost`; equal costs keep their plan order."""
    return sorted(runs, key=lambda r: (-expected_cost(r.scenario), r.index))
