"""Scale benchmark: real-time factors, per-stage times and peak RSS of whole runs.

Three workloads, each through the real engine (:class:`simnet.engine.Simulation`) and the
``simnet run`` pipeline (:func:`simnet.runner.execute`: simulate, score, write):

- ``campus8``: 8 mast cameras at 30 fps around a 40 m x 40 m plaza with 60 walkers, SORT,
  orientation galleries every 30 frames over a full mesh; the whole command (load, build,
  loop, metrics, outputs) against simulated time;
- ``campus8`` memory: peak RSS of that run at several durations (default 60 / 300 / 600 s
  simulated) and the growth per simulated second fitted over them;
- ``drones``: 1000 drones (random waypoints over 2 km x 2 km, 30 m altitude) with 10 Hz
  cameras over an empty world, SORT, a gallery broadcast per node at 1 Hz, range topology
  (100 m) re-evaluated at 1 Hz, time-based Gilbert-Elliott loss. An empty world gives a node
  no tracks to share, so before the run each node's track book is given 5 old tracks of 6
  orientation bins x 128 fp16 features (what it would hold after having seen 5 people):
  every second the node's real fusion step encodes and broadcasts a real ~8 kB gallery
  message that its neighbours receive, decode and cache (with nothing active to associate).
  Loading the 1000-sensor YAML is timed on its own, listed and as a template.

Every workload runs in a child process (a fresh interpreter) so peak RSS
(``resource.getrusage(RUSAGE_SELF).ru_maxrss``) is that run's alone. The metrics pass is
also measured on its own: on Linux the process's peak RSS (``VmHWM``) is reset when the pass
starts (``/proc/self/clear_refs``), so ``peak_rss_metrics_mb`` is the pass's peak and
``rss_before_metrics_mb`` the resident memory it started from.

Run: ``PYTHONPATH=. python benchmarks/run.py scale`` (full durations), or
``PYTHONPATH=. python benchmarks/bench_scale.py --quick`` (short durations, for iterating).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import yaml

REPO = Path(__file__).resolve().parents[1]

FULL = {"campus8_s": 60.0, "memory_s": (60.0, 300.0, 600.0), "drones_s": 20.0, "drones_n": 1000}
QUICK = {"campus8_s": 10.0, "memory_s": (10.0, 20.0, 40.0), "drones_s": 5.0, "drones_n": 1000}


# --- scenarios ----------------------------------------------------------------------------


def _image_sort(params: dict[str, Any]) -> dict[str, Any]:
    """SORT on image boxes (``frame: image`` where the engine also offers ground tracking,
    so the workload stays the same across versions)."""
    from simnet.scenario import TrackerConfig

    out: dict[str, Any] = {"id": "sort", "params": params}
    if "frame" in TrackerConfig.model_fields:
        out["frame"] = "image"
    return out


def campus8_scenario(duration: float, seed: int = 11) -> dict[str, Any]:
    """8 cameras at 30 fps, 60 walkers, SORT, galleries every 30 frames, full mesh."""
    sensors = []
    cx, cy, radius = 20.0, 20.0, 26.0
    for i in range(8):
        a = 2.0 * math.pi * i / 8
        sensors.append(
            {
                "id": f"cam{i}",
                "platform": {
                    "kind": "mast",
                    "pose": {
                        "x": round(cx + radius * math.cos(a), 3),
                        "y": round(cy + radius * math.sin(a), 3),
                        "z": 6.0,
                        "yaw": round(math.degrees(a) + 180.0, 3),
                        "pitch": -20.0,
                    },
                },
                "camera": {"fps": 30, "width": 1280, "height": 720, "hfov": 70},
                "detector": {"p_detect": 0.92, "box_noise": 0.04, "clutter_rate": 0.3},
            }
        )
    return {
        "name": "scale_campus8",
        "seed": seed,
        "duration": duration,
        "world": {"kind": "walkers", "region": [0, 0, 40, 40], "n_walkers": 60},
        "sensors": sensors,
        "network": {"topology": {"kind": "full"}, "link": {"latency": 0.02}},
        "tracker": _image_sort({"max_age": 10, "min_hits": 3}),
        "fusion": {"policy": "orientation", "period_frames": 30, "precision": "fp16", "bins": 6},
    }


def drones_scenario(n: int, duration: float, seed: int = 13) -> dict[str, Any]:
    """``n`` mobile drones at 10 Hz over an empty world, range links, Gilbert-Elliott loss."""
    rng = np.random.default_rng(seed)
    area = 2000.0 * math.sqrt(n / 1000.0)  # constant density: ~7.9 neighbours within 100 m
    xy = rng.uniform(0.0, area, (n, 2)).round(2)
    sensors = [
        {
            "id": f"d{i:04d}",
            "platform": {
                "kind": "drone",
                "pose": {"x": float(x), "y": float(y), "z": 30.0, "pitch": -55.0},
                "mobility": {
                    "kind": "random_waypoint",
                    "box": [0.0, 0.0, area, area],
                    "vmin": 2.0,
                    "vmax": 10.0,
                },
                "yaw_follows_heading": True,
            },
            "camera": {"fps": 10, "width": 960, "height": 720, "hfov": 80},
            "detector": {"clutter_rate": 0.0},
        }
        for i, (x, y) in enumerate(xy.tolist())
    ]
    return {
        "name": "scale_drones",
        "seed": seed,
        "duration": duration,
        "world": {"kind": "walkers", "region": [0, 0, area, area], "n_walkers": 0},
        "sensors": sensors,
        "network": {
            "topology": {"kind": "range", "range_m": 100.0, "period": 1.0},
            "link": {
                "latency": 0.002,
                "rate_bps": 12e6,
                "loss": {"kind": "gilbert_elliott_time", "mean_good": 20.0, "mean_bad": 2.0},
            },
            "interface": {"mtu_bytes": 1500, "header_bytes": 28, "buffer_bytes": 262144},
        },
        "tracker": _image_sort({"max_age": 5, "min_hits": 2}),
        "fusion": {
            "policy": "orientation",
            "period_frames": 10,
            "precision": "fp16",
            "bins": 6,
            "refresh_every": 1,
            "cache_ttl_s": 1.0e6,
        },
        "output": {"world_rate": 0.0},
    }


def drones_template(n: int, duration: float, seed: int = 13) -> dict[str, Any]:
    """:func:`drones_scenario` written as ``sensors: {count, template, placement}``."""
    data = drones_scenario(1, duration, seed)
    area = 2000.0 * math.sqrt(n / 1000.0)
    template = {k: v for k, v in data["sensors"][0].items() if k != "id"}
    template["platform"]["mobility"]["box"] = [0.0, 0.0, area, area]
    template["platform"]["pose"] = {"z": 30.0, "pitch": -55.0}
    data["sensors"] = {
        "count": n,
        "id_format": "d{index:04d}",
        "template": template,
        "placement": {"box": [0.0, 0.0, area, area]},
    }
    data["world"]["region"] = [0, 0, area, area]
    return data


def seed_galleries(sim: Any, tracks: int = 5, seed: int = 0) -> None:
    """Give every node's track book ``tracks`` tracks with features in every bin.

    The tracks were last seen long before the run (frame -1000, t = -100 s), so they are
    not active (the world is empty: nothing to associate) but every gallery refresh sends
    them (``refresh_every: 1``, ``cache_ttl_s`` far longer than the run).
    """
    rng = np.random.default_rng(seed)
    edges = np.linspace(-0.9, 0.9, 6)
    for node in sim.nodes:
        book = node.agent.book
        ids = np.arange(1, tracks + 1, dtype=np.int64)
        boxes = np.tile([100.0, 100.0, 40.0, 100.0], (tracks, 1))
        for s2t in edges:
            feats = rng.standard_normal((tracks, 128)).astype(np.float32)
            book.add(-1000, -100.0, ids, boxes, feats, np.full(tracks, s2t))


# --- child measurements -------------------------------------------------------------------


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: kB


def _status_mb(key: str) -> float | None:
    """A ``/proc/self/status`` memory figure (``VmRSS``, ``VmHWM``), MB; None off Linux."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith(key + ":"):
                return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def _reset_peak() -> bool:
    """Reset this process's peak RSS (``VmHWM``) to its current RSS (Linux >= 4.0), so the
    peak of one stage can be read; False where that is not possible."""
    try:
        Path("/proc/self/clear_refs").write_text("5")
    except OSError:
        return False
    return True


def _instrument(sim: Any) -> dict[str, float]:
    """Wrap each node's sensing, tracker, fusion, receive and logging calls with timers
    (seconds accumulated per stage; what is left of the loop is the engine and network)."""
    spent: dict[str, float] = {}

    def timed(stage: str, fn: Any) -> Any:
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[stage] = spent.get(stage, 0.0) + time.perf_counter() - t0

        return wrapper

    batch = getattr(sim, "view_batch", None)  # the views of cameras batched by time
    if batch is not None:
        batch.view = timed("sensing", batch.view)
    for node in sim.nodes:
        node.sensor.observe = timed("sensing", node.sensor.observe)
        node.tracker.step = timed("tracker", node.tracker.step)
        node.agent.observe = timed("fusion", node.agent.observe)
        node.agent.tick = timed("fusion", node.agent.tick)
        node.agent.receive = timed("receive", node.agent.receive)
        node._log = timed("logging", node._log)
    return spent


def _spool_kwargs(out: Path) -> dict[str, Any]:
    """``spool=`` for :class:`Simulation` as ``simnet run`` passes it (if the engine has it)."""
    import inspect

    from simnet.engine import Simulation

    if "spool" not in inspect.signature(Simulation).parameters:
        return {}  # an engine without streamed tables (before the scale work)
    spool = out / ".spool"
    spool.mkdir()
    return {"spool": spool}


def _child(
    kind: str, duration: float, n: int, out: Path, breakdown: bool = False
) -> dict[str, Any]:
    """One whole run in this process, as ``simnet run`` does it (:func:`simnet.runner.execute`:
    tables streamed to a spool folder, metrics, run folder), timed stage by stage; peak RSS
    (MB) after the loop and at the end."""
    from simnet.engine import Simulation
    from simnet.errors import InputError
    from simnet.metrics import run_metrics
    from simnet.outputs import write_run
    from simnet.scenario import load_scenario

    data = campus8_scenario(duration) if kind == "campus8" else drones_scenario(n, duration)
    path = out / f"{kind}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
    stages: dict[str, float] = {}
    t0 = time.perf_counter()
    loaded = load_scenario(path)
    stages["load"] = time.perf_counter() - t0
    extra: dict[str, Any] = {}
    if kind == "drones":
        tpath = out / "drones_template.yaml"
        tpath.write_text(yaml.safe_dump(drones_template(n, duration)), encoding="utf-8")
        t0 = time.perf_counter()
        try:
            load_scenario(tpath)
            extra["load_template_s"] = round(time.perf_counter() - t0, 3)
        except InputError:  # an engine without sensor templates (before the scale work)
            extra["load_template_s"] = None
    t0 = time.perf_counter()
    sim = Simulation(loaded, **_spool_kwargs(out))
    if kind == "drones":
        seed_galleries(sim)
    spent = _instrument(sim) if breakdown else None
    stages["build"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    result = sim.run()
    stages["loop"] = time.perf_counter() - t0
    rss_loop = _peak_rss_mb()
    rss_before_metrics = _status_mb("VmRSS")
    stage_peak = _reset_peak()
    t0 = time.perf_counter()
    metrics = run_metrics(result) if loaded.scenario.output.metrics else {}
    stages["metrics"] = time.perf_counter() - t0
    rss_metrics = _status_mb("VmHWM") if stage_peak else None
    t0 = time.perf_counter()
    write_run(result, loaded, out / "run", metrics)
    stages["outputs"] = time.perf_counter() - t0
    total = sum(stages.values())
    net = metrics.get("network", {})
    return {
        "kind": kind,
        "sim_s": duration,
        "nodes": len(loaded.scenario.sensors),
        "stages_s": {k: round(v, 3) for k, v in stages.items()},
        "total_s": round(total, 3),
        "realtime_run": round(duration / total, 3),
        "realtime_loop": round(duration / stages["loop"], 3),
        "metrics_share": round(stages["metrics"] / total, 3),
        "peak_rss_loop_mb": round(rss_loop, 1),
        "peak_rss_mb": round(_peak_rss_mb(), 1),
        # the metrics pass alone: resident memory when it starts and its peak (VmHWM reset
        # before the pass); None where /proc does not allow it
        "rss_before_metrics_mb": _round(rss_before_metrics),
        "peak_rss_metrics_mb": _round(rss_metrics),
        "rows": _rows(result.tables),
        "messages_delivered": int(np.isfinite(result.tables["messages"]["delivered_at"]).sum()),
        "bytes_on_air": net.get("bytes_on_air_total"),
        "load_avg_1min": round(os.getloadavg()[0], 2),
        **extra,
        **({} if spent is None else {"loop_breakdown_s": _breakdown(spent, stages["loop"])}),
    }


def _round(value: float | None) -> float | None:
    return None if value is None else round(value, 1)


def _breakdown(spent: dict[str, float], loop: float) -> dict[str, float]:
    out = {k: round(v, 3) for k, v in sorted(spent.items())}
    out["engine_network_other"] = round(loop - sum(spent.values()), 3)
    return out


def _rows(tables: Any) -> dict[str, int]:
    if hasattr(tables, "rows"):
        return {k: tables.rows(k) for k in tables}
    return {k: len(v) for k, v in tables.items()}


def measure(kind: str, duration: float, n: int = 1000, breakdown: bool = False) -> dict[str, Any]:
    """Run :func:`_child` in a fresh interpreter and return its figures (``breakdown``: also
    time the loop's stages, which adds a little overhead)."""
    with tempfile.TemporaryDirectory(prefix="simnet-scale-") as tmp:
        env = {**os.environ, "PYTHONPATH": str(REPO)}
        env.setdefault("OPENBLAS_NUM_THREADS", "1")
        env.setdefault("OMP_NUM_THREADS", "1")
        cmd = [sys.executable, __file__, "--child", kind, str(duration), str(n), tmp]
        cmd += ["--breakdown"] if breakdown else []
        proc = subprocess.run(cmd, capture_output=True, text=True, env=env, check=False)
        if proc.returncode != 0:
            raise RuntimeError(f"{kind} child failed:\n{proc.stderr[-4000:]}")
        return json.loads(proc.stdout.strip().splitlines()[-1])


def growth_mb_per_s(points: list[tuple[float, float]]) -> float:
    """Least-squares slope of peak RSS (MB) against simulated seconds."""
    t = np.array([p[0] for p in points])
    r = np.array([p[1] for p in points])
    if len(t) < 2:
        return float("nan")
    return float(np.polyfit(t, r, 1)[0])


def run(quick: bool = False) -> dict[str, Any]:
    """Every figure of the scale benchmark (see the module doc)."""
    cfg = QUICK if quick else FULL
    campus = measure("campus8", cfg["campus8_s"])
    memory = [campus] if campus["sim_s"] in cfg["memory_s"] else []
    for d in cfg["memory_s"]:
        if d != campus["sim_s"]:
            memory.append(measure("campus8", d))
    memory.sort(key=lambda m: m["sim_s"])
    points = [(m["sim_s"], m["peak_rss_mb"]) for m in memory]
    slope = growth_mb_per_s(points)
    loop_points = [(m["sim_s"], m["peak_rss_loop_mb"]) for m in memory]
    metric_points = [
        (m["sim_s"], m["peak_rss_metrics_mb"])
        for m in memory
        if m.get("peak_rss_metrics_mb") is not None
    ]
    drones = measure("drones", cfg["drones_s"], cfg["drones_n"])
    return {
        "mode": "quick" if quick else "full",
        "campus8": campus,
        "campus8_memory": {
            "peak_rss_mb": {f"{int(t)}s": r for t, r in points},
            "peak_rss_loop_mb": {f"{int(t)}s": r for t, r in loop_points},
            "stages_s": {f"{int(m['sim_s'])}s": m["stages_s"] for m in memory},
            "growth_mb_per_sim_s": round(slope, 3),
            # the loop alone (simulation and streamed tables) against the whole run (the
            # metrics pass holds one camera's rows at a time)
            "growth_loop_mb_per_sim_s": round(growth_mb_per_s(loop_points), 3),
            "peak_rss_metrics_mb": {f"{int(t)}s": r for t, r in metric_points},
            "growth_metrics_mb_per_sim_s": round(growth_mb_per_s(metric_points), 3),
            "extrapolated_1h_mb": round(points[-1][1] + slope * (3600 - points[-1][0]), 0),
        },
        "drones": drones,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="short durations")
    parser.add_argument("--child", nargs=4, metavar=("KIND", "DURATION", "N", "DIR"))
    parser.add_argument("--only", choices=("campus8", "drones"), help="one workload, one run")
    parser.add_argument("--duration", type=float, default=None)
    parser.add_argument("--nodes", type=int, default=1000)
    parser.add_argument("--breakdown", action="store_true", help="time the loop's stages")
    args = parser.parse_args(argv)
    if args.child:
        kind, duration, n, folder = args.child
        print(json.dumps(_child(kind, float(duration), int(n), Path(folder), args.breakdown)))
        return 0
    if args.only:
        cfg = QUICK if args.quick else FULL
        d = args.duration or (cfg["campus8_s"] if args.only == "campus8" else cfg["drones_s"])
        print(json.dumps(measure(args.only, d, args.nodes, args.breakdown), indent=2))
        return 0
    print(json.dumps(run(args.quick), indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
