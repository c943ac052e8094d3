"""Network benchmarks: a large mobile network on the real engine, and the
cost per delivery.

(a) ``mobile``: the scale benchmark's swarm (:func:`benchmarks.bench_scale.drones_scenario`)
    run by :class:`simnet.engine.Simulation` itself: 1000 random-waypoint drones with 10 Hz
    cameras (sensing, SORT, fusion and logging every frame), range links re-evaluated at 1 Hz,
    time-based Gilbert–Elliott loss and a real ~8 kB gallery broadcast per node per second.
    Figure: simulated seconds per second of this process's CPU time, and per wall second
    (which depends on the load of the shared machine, reported with the load average).
(b) ``delivery``: CPU time per delivered message through the network against a bare
    SimPy timeout + callback in the same process (goal: ratio <= 3).

Run: ``PYTHONPATH=. python benchmarks/bench_network.py``.
"""

from __future__ import annotations

import json
import os
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import simpy
import yaml

from benchmarks.bench_scale import drones_scenario, seed_galleries
from simnet.engine import Simulation
from simnet.network.base import Delivery
from simnet.network.config import NetworkConfig
from simnet.network.factory import build_network
from simnet.rng import RngFactory
from simnet.scenario import load_scenario

N_NODES = 1000
SIM_S = 5.0


def bench_mobile(
    sim_s: float = SIM_S, n_nodes: int = N_NODES, medium: dict[str, Any] | None = None
) -> dict[str, Any]:
    """Case (a): simulated seconds per CPU second of the swarm on the real engine.

    ``medium`` is a ``network.medium`` section (default: independent links).
    """
    scenario = drones_scenario(n_nodes, sim_s)
    if medium is not None:
        scenario["network"]["medium"] = medium
    with tempfile.TemporaryDirectory(prefix="simnet-bench-") as tmp:
        path = Path(tmp) / "swarm.yaml"
        path.write_text(yaml.safe_dump(scenario, sort_keys=False))
        sim = Simulation(load_scenario(path))
    seed_galleries(sim)
    start, start_wall = time.process_time(), time.perf_counter()
    result = sim.run()
    cpu, wall = time.process_time() - start, time.perf_counter() - start_wall
    messages = result.tables["messages"]
    deliveries = int(np.isfinite(messages["delivered_at"].to_numpy()).sum())
    return {
        "mobile_nodes": n_nodes,
        "mobile_sim_s": sim_s,
        "mobile_cpu_s": round(cpu, 3),
        "mobile_speedup": round(sim_s / cpu, 3),
        "mobile_speedup_wall": round(sim_s / wall, 3),
        "mobile_load_avg_1min": os.getloadavg()[0],
        "mobile_frames": result.sim_events,
        "mobile_attempts": len(messages),
        "mobile_deliveries": deliveries,
    }


def _ticker(env: simpy.Environment, n: int, period: float, work: Any) -> None:
    """A chain of ``n`` timeouts, each callback calling ``work()`` and scheduling the next."""
    left = [n]

    def tick(_ev: simpy.Event) -> None:
        work()
        left[0] -= 1
        if left[0]:
            env.timeout(period).callbacks.append(tick)

    env.timeout(period).callbacks.append(tick)


def _bare(n: int) -> float:
    """Seconds per bare timeout + callback (a self-rescheduling chain)."""
    env = simpy.Environment()
    _ticker(env, n, 0.001, lambda: None)
    start = time.process_time()
    env.run()
    return (time.process_time() - start) / n


def _through_network(n: int, receivers: int) -> float:
    """Seconds the network adds per delivered message (one send per tick of a chain)."""
    env = simpy.Environment()
    nodes = ["hub", *[f"r{i}" for i in range(receivers)]]
    cfg = NetworkConfig.model_validate({"topology": {"kind": "star"}, "link": {"latency": 0.01}})
    net = build_network(env, cfg, nodes, RngFactory(0), lambda _n, _t: np.zeros(3), Path("."))
    count = [0]

    def on_delivery(_d: Delivery) -> None:
        count[0] += 1

    for name in nodes:
        net.attach(name, on_delivery)
    net.start()
    payload = bytes(100)
    dst = None if receivers > 1 else "r0"
    sends = n // receivers
    _ticker(env, sends, 0.001, lambda: net.send("hub", payload, "gallery", dst))
    start = time.process_time()
    env.run()
    wall = time.process_time() - start
    assert count[0] == sends * receivers
    return (wall - _bare(sends) * sends) / count[0]


def bench_delivery(n: int = 200_000, repeat: int = 3) -> dict[str, float]:
    """Case (b): network cost per delivered message against a bare timeout + callback.

    The network cost is the time of a chain of ticks that each send a message, minus
    the time of the same chain without sends, per delivered message (CPU time).
    """
    bare = min(_bare(n) for _ in range(repeat))
    unicast = min(_through_network(n, 1) for _ in range(repeat))
    bcast = min(_through_network(n, 10) for _ in range(repeat))
    return {
        "bare_timeout_callback_us": bare * 1e6,
        "unicast_delivery_us": unicast * 1e6,
        "unicast_ratio": unicast / bare,
        "broadcast10_delivery_us": bcast * 1e6,
        "broadcast10_ratio": bcast / bare,
    }


def run() -> dict[str, float]:
    """All network benchmark figures."""
    return {**bench_delivery(), **bench_mobile()}


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
