"""Network benchmarks (DESIGN.md §3): speed of a large mobile network, cost per delivery.

(a) ``mobile``: 1000 random-waypoint platforms, range-based links (updated at 1 Hz),
    time-based Gilbert–Elliott loss, 8 kB gallery broadcasts at 1 Hz per node, and a
    10 Hz frame tick per node running the null tracker (one SimPy timeout per frame,
    as the engine's per-sensor process does). Figure: simulated seconds per second of
    this process's CPU time (goal >= 20), and per wall second (depends on the load of
    the shared machine, reported with the load average).
(b) ``delivery``: CPU time per delivered message through the network against a bare
    SimPy timeout + callback in the same process (goal: ratio <= 3).

Run: ``PYTHONPATH=. python benchmarks/bench_network.py``.
"""

from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any

import numpy as np
import simpy

from simnet.mobility import MobilityConfig, build_mobility
from simnet.network.base import Delivery
from simnet.network.config import NetworkConfig
from simnet.network.factory import build_network
from simnet.rng import RngFactory
from trackers.null import NullTracker
from trackers.types import Detections

N_NODES = 1000
AREA_M = 2000.0  # square side; with RANGE_M gives ~7.9 neighbours on average
RANGE_M = 100.0
GALLERY_BYTES = 8 * 1024
FPS = 10
SEND_EVERY = 10  # frames: 1 Hz
SIM_S = 20.0


def _mobile_network(
    env: simpy.Environment, seed: int, medium: dict | None = None
) -> tuple[Any, list[str]]:
    nodes = [f"d{i}" for i in range(N_NODES)]
    rngs = RngFactory(seed)
    mcfg = MobilityConfig.model_validate(
        {"kind": "random_waypoint", "box": [0, 0, AREA_M, AREA_M], "vmin": 2.0, "vmax": 10.0}
    )
    place = rngs("bench/placement")
    mobs = {
        n: build_mobility(
            mcfg, np.array([*place.uniform(0, AREA_M, 2), 30.0]), rngs(f"platform/{n}")
        )
        for n in nodes
    }
    cfg = NetworkConfig.model_validate(
        {
            "topology": {"kind": "range", "range_m": RANGE_M, "period": 1.0},
            "link": {
                "latency": 0.002,
                "rate_bps": 12e6,
                "loss": {"kind": "gilbert_elliott_time", "mean_good": 20.0, "mean_bad": 2.0},
            },
            "interface": {"mtu_bytes": 1500, "header_bytes": 28, "buffer_bytes": 262144},
            "medium": medium or {"kind": "independent"},
        }
    )
    net = build_network(env, cfg, nodes, rngs, lambda n, t: mobs[n].position(t), Path("."))
    return net, nodes


def bench_mobile(
    sim_s: float = SIM_S, seed: int = 1, tracker: bool = False, medium: dict | None = None
) -> dict[str, float]:
    """Case (a): simulated seconds per CPU second of the 1000-node mobile network.

    ``tracker`` calls the null tracker's ``step`` in every frame (its own cost is the
    lead's ``TrackFrame.empty()``); otherwise the frame tick only yields its timeout.
    ``medium`` is a ``network.medium`` section (default: independent links).
    """
    env = simpy.Environment()
    net, nodes = _mobile_network(env, seed, medium)
    received = [0]

    def on_delivery(_d: Delivery) -> None:
        received[0] += 1

    for n in nodes:
        net.attach(n, on_delivery)
    payload = bytes(GALLERY_BYTES)
    empty = Detections.empty()
    dt = 1.0 / FPS
    step = tracker

    def frames(node: str, offset: float) -> Any:
        null = NullTracker()
        yield env.timeout(offset)
        k = 0
        while True:
            if step:
                null.step(empty, dt)
            if k % SEND_EVERY == 0:
                net.send(node, payload, "gallery")
            k += 1
            yield env.timeout(dt)

    offsets = np.random.default_rng(seed).uniform(0.0, dt, len(nodes))
    start, start_wall = time.process_time(), time.perf_counter()
    for n, off in zip(nodes, offsets.tolist(), strict=True):
        env.process(frames(n, off))
    net.start()
    env.run(until=sim_s)
    cpu, wall = time.process_time() - start, time.perf_counter() - start_wall
    deliveries = int(np.isfinite(net.records.delivered_at).sum())
    key = "mobile_null_tracker" if tracker else "mobile"
    return {
        f"{key}_nodes": len(nodes),
        f"{key}_sim_s": sim_s,
        f"{key}_cpu_s": cpu,
        f"{key}_speedup": sim_s / cpu,
        f"{key}_speedup_wall": sim_s / wall,
        f"{key}_load_avg_1min": os.getloadavg()[0],
        f"{key}_attempts": len(net.records),
        f"{key}_deliveries": deliveries,
        f"{key}_receivers_per_broadcast": len(net.records) / max(net.transmissions, 1),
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
    return {**bench_delivery(), **bench_mobile(), **bench_mobile(tracker=True)}


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
