"""Cost of the shared CSMA/CA channel against independent links, in one process.

(a) ``drone_swarm``: the drone_swarm scenario (shortened to ``DRONE_S`` simulated
    seconds) with its independent links and with ``network.medium: shared`` at the
    same 1 Mbit/s, carrier sense and interference at twice the 40 m link range.
    Figure: wall-time ratio shared / independent (goal <= 2). The shared channel
    also changes what is delivered (it is congested), so the fusion work differs.
(b) ``mobile``: the 1000-node mobile network of ``bench_network`` (range links,
    8 kB broadcasts at 1 Hz per node, 10 Hz frame ticks) with the shared channel at
    12 Mbit/s, carrier sense and interference 200 m. Figure: simulated seconds per
    CPU second (goal >= 10) and the same for independent links.

Run: ``PYTHONPATH=. python benchmarks/bench_medium.py`` (or ``benchmarks/run.py medium``).
"""

from __future__ import annotations

import importlib.util
import json
import os
import time
from pathlib import Path
from typing import Any

from simnet.engine import Simulation
from simnet.scenario import load_scenario

HERE = Path(__file__).resolve().parent
DRONE = HERE.parent / "scenarios" / "drone_swarm.yaml"
DRONE_S = 30
SHARED_DRONE = [
    "network.medium.kind=shared",
    "network.medium.rate_bps=1e6",
    "network.medium.carrier_sense_m=80",
    "network.medium.interference_m=80",
]
SHARED_MOBILE = {
    "kind": "shared",
    "rate_bps": 12e6,
    "carrier_sense_m": 200.0,
    "interference_m": 200.0,
}


def _drone(extra: list[str]) -> tuple[float, dict[str, Any]]:
    loaded = load_scenario(DRONE, [f"duration={DRONE_S}", *extra])
    start = time.perf_counter()
    result = Simulation(loaded).run()
    return time.perf_counter() - start, result.network_summary


def bench_drone_swarm() -> dict[str, float]:
    """Case (a): wall time of drone_swarm with the shared channel over independent links."""
    indep, net_i = _drone([])
    shared, net_s = _drone(SHARED_DRONE)
    return {
        "drone_swarm_sim_s": DRONE_S,
        "drone_swarm_independent_wall_s": indep,
        "drone_swarm_shared_wall_s": shared,
        "drone_swarm_ratio": shared / indep,
        "drone_swarm_independent_transmissions": net_i["transmissions"],
        "drone_swarm_shared_transmissions": net_s["transmissions"],
        "drone_swarm_shared_utilisation_mean": net_s["medium"]["utilisation_mean"],
        "drone_swarm_load_avg_1min": os.getloadavg()[0],
    }


def _bench_network() -> Any:
    spec = importlib.util.spec_from_file_location("bench_network", HERE / "bench_network.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def bench_mobile(sim_s: float = 10.0) -> dict[str, float]:
    """Case (b): the 1000-node mobile network with independent links and the shared channel."""
    bn = _bench_network()
    indep = bn.bench_mobile(sim_s=sim_s)
    shared = bn.bench_mobile(sim_s=sim_s, medium=SHARED_MOBILE)
    out = {f"independent_{k}": v for k, v in indep.items()}
    out.update({f"shared_{k}": v for k, v in shared.items()})
    out["mobile_cpu_ratio"] = shared["mobile_cpu_s"] / indep["mobile_cpu_s"]
    return out


def run() -> dict[str, float]:
    """All shared-medium benchmark figures."""
    return {**bench_mobile(), **bench_drone_swarm()}


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
