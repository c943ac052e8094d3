"""Engine cost per frame event against a bare SimPy timeout loop, in one process.

Two engine figures:

- ``overhead``: an empty world and the null tracker, so only the engine's own work per
  frame (scheduling, sensing an empty world, logging) is measured;
- ``quickstart``: the quickstart scenario as shipped (walkers, detector, SORT, fusion).

Each is reported as wall time per frame event and as a ratio to the cost of one
``yield env.timeout(dt)`` iteration of a bare SimPy process.
"""

from __future__ import annotations

import time
from pathlib import Path

import simpy

from simnet.engine import Simulation
from simnet.scenario import load_scenario

REPO = Path(__file__).resolve().parents[1]
QUICKSTART = REPO / "scenarios" / "quickstart.yaml"


def bare_simpy_cost(n_events: int = 200_000, n_procs: int = 3) -> float:
    """Seconds per event of bare SimPy processes that only yield timeouts."""
    env = simpy.Environment()
    per = n_events // n_procs

    def proc(env: simpy.Environment):  # type: ignore[no-untyped-def]
        for _ in range(per):
            yield env.timeout(0.1)

    for _ in range(n_procs):
        env.process(proc(env))
    start = time.perf_counter()
    env.run()
    return (time.perf_counter() - start) / (per * n_procs)


def engine_cost(overrides: list[str]) -> tuple[float, int, float]:
    """(seconds per frame event, events, wall seconds) of the engine on the quickstart."""
    loaded = load_scenario(QUICKSTART, overrides)
    sim = Simulation(loaded)
    start = time.perf_counter()
    result = sim.run()
    wall = time.perf_counter() - start
    events = result.sim_events
    return wall / max(events, 1), events, wall


def run() -> dict:
    bare = min(bare_simpy_cost() for _ in range(3))
    overhead, n_over, _ = engine_cost(
        [
            "world.n_walkers=0",
            "tracker.id=none",
            "tracker.params={}",
            "fusion.policy=none",
            "duration=200",
            "sensors[0].detector.clutter_rate=0",
            "sensors[1].detector.clutter_rate=0",
            "sensors[2].detector.clutter_rate=0",
        ]
    )
    full, n_full, wall_full = engine_cost([])
    return {
        "bare_simpy_us_per_event": round(bare * 1e6, 3),
        "engine_overhead_us_per_frame": round(overhead * 1e6, 2),
        "engine_overhead_ratio": round(overhead / bare, 1),
        "quickstart_us_per_frame": round(full * 1e6, 1),
        "quickstart_ratio": round(full / bare, 1),
        "quickstart_wall_s": round(wall_full, 3),
        "frame_events": {"overhead": n_over, "quickstart": n_full},
    }


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))
