"""The measured tables of docs/ground.md: image vs image+compensation vs ground tracking.

Runs named variants of ``drone_swarm`` and ``plaza_overlap`` over seeds (each run one
process, one after the other) and appends one JSON line per run to ``--out``; ``--table``
prints the markdown tables (means over seeds ± the half-width of the 95 % confidence
interval of the mean, Student t) from that file.

    python scripts/ground_study.py --scenario drone_swarm --seeds 3 4 5 --out runs/ground.jsonl
    python scripts/ground_study.py --table runs/ground.jsonl
    python scripts/ground_study.py --ratio runs/ground.jsonl   # online IDF1 / detections'

``--sweep DIR`` reads an exported ``scenarios/sweeps/pose_error.yaml`` sweep
(``results.parquet``), prints per policy the mean multi-camera IDF1 over seeds for every
(GNSS bias σ, yaw σ) cell with a monotonicity check, and with ``--figure PNG`` draws
multi-camera IDF1 against the pose error per policy.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

N_SENSORS = {"drone_swarm": 11, "plaza_overlap": 5}

#: Position gating across one batch period: the galleries a node associates at a batch are
#: the ones its neighbours sent at the previous batch (one period, 2 s, earlier), so with
#: the default ``overlap_s`` (1 s) every pair of live tracks is checked by transit time and
#: the Mahalanobis gate never applies; 2.5 s covers the period and the latency.
OVERLAP = "fusion.overlap_s=2.5"
#: Sensor registration as measured in docs/ground.md (chosen on tuning seeds 101, 102).
REGISTRATION = "fusion.registration={enabled: true}"


def _zero_error(scenario: str) -> list[str]:
    return [f"sensors[{i}].platform.pose_error={{}}" for i in range(N_SENSORS[scenario])]


def variants(scenario: str) -> dict[str, list[str]]:
    """Override lists of the study's variants of ``scenario``."""
    image = ["tracker.frame=image", "tracker.id=sort", "tracker.params={max_age: 4, min_hits: 2}"]
    out = {
        "image SORT": image,
        "image SORT + compensation": [
            *image[:2],
            "tracker.params={max_age: 4, min_hits: 2, motion_compensation: true}",
        ],
        "ground SORT": ["tracker.id=sort"],
        "ground appearance": [],
        "ground appearance, zero pose error": _zero_error(scenario),
    }
    if scenario == "plaza_overlap":
        out.update(
            {
                "fusion none": ["fusion.policy=none"],
                "fusion orientation, no gating": ["fusion.position_gating=false"],
                "fusion positions": ["fusion.policy=positions"],
                "fusion detections (central)": ["fusion.policy=detections"],
                "fusion orientation + registration": [REGISTRATION],
                "fusion orientation, overlap 2.5 s": [OVERLAP],
                "fusion orientation, overlap 2.5 s + registration": [OVERLAP, REGISTRATION],
                "fusion positions, overlap 2.5 s": ["fusion.policy=positions", OVERLAP],
                "fusion positions, overlap 2.5 s + registration": [
                    "fusion.policy=positions",
                    OVERLAP,
                    REGISTRATION,
                ],
                "fusion positions + registration": ["fusion.policy=positions", REGISTRATION],
            }
        )
        if _has_policy("central"):
            out["fusion central"] = ["fusion.policy=central"]
    return out


def _has_policy(name: str) -> bool:
    """Whether this checkout's fusion config accepts ``policy: name``."""
    from simnet.fusion.config import FusionConfig

    try:
        FusionConfig(policy=name)
    except ValueError:
        return False
    return True


def run_one(scenario: str, name: str, overrides: list[str], seed: int) -> dict:
    """Run one variant and return its figures."""
    from simnet.runner import execute
    from simnet.scenario import load_scenario

    loaded = load_scenario(REPO / "scenarios" / f"{scenario}.yaml", [*overrides, f"seed={seed}"])
    with tempfile.TemporaryDirectory() as tmp:
        result, m, _ = execute(loaded, Path(tmp) / "run")
    cams = m["cameras"]
    moving = [s.id for s in loaded.scenario.sensors if s.platform.moving]
    drones = [s.id for s in loaded.scenario.sensors if s.platform.kind == "drone"]
    duration = loaded.scenario.duration
    n_nodes = len(loaded.scenario.sensors)
    return {
        "scenario": scenario,
        "variant": name,
        "seed": seed,
        "moving_idf1": float(np.mean([cams[c]["IDF1"] for c in moving if c in cams])),
        "drone_idf1": float(np.mean([cams[c]["IDF1"] for c in drones if c in cams])),
        "camera_idf1": {c: v["IDF1"] for c, v in cams.items()},
        "ground_drone_idf1": _mean_ground(m, drones),
        "moving_idsw": float(np.mean([cams[c]["IDSW"] for c in moving if c in cams])),
        "multicam_idf1": m["multicam"]["IDF1"],
        "multicam_online_idf1": m["multicam_online"]["IDF1"],
        "ground_multicam_idf1": m.get("ground", {}).get("multicam", {}).get("IDF1"),
        "ground_rmse": m.get("ground", {}).get("multicam", {}).get("RMSE"),
        "bytes_per_node_s": m["network"]["bytes_on_air_total"] / n_nodes / duration,
        "wall_s": result.wall_time,
    }


def _mean_ground(m: dict, cams: list[str]) -> float | None:
    """Mean ground-plane IDF1 (1 m) of ``cams`` (None without a ground block)."""
    g = m.get("ground", {}).get("cameras", {})
    vals = [g[c]["IDF1"] for c in cams if c in g]
    return float(np.mean(vals)) if vals else None


def _cell(x: np.ndarray) -> str:
    """Mean ± half-width of the 95 % confidence interval of the mean (Student t)."""
    from scipy import stats

    x = x[np.isfinite(x)]
    if len(x) == 0:
        return "–"
    if len(x) == 1:
        return f"{x[0]:.3f}"
    h = float(stats.t.ppf(0.975, len(x) - 1)) * float(np.std(x, ddof=1)) / np.sqrt(len(x))
    return f"{np.mean(x):.3f} ± {h:.3f}"


def table(path: Path) -> str:
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    keys = [
        "drone_idf1",
        "ground_drone_idf1",
        "moving_idf1",
        "moving_idsw",
        "multicam_idf1",
        "multicam_online_idf1",
        "ground_multicam_idf1",
        "ground_rmse",
        "bytes_per_node_s",
    ]
    out = []
    for scenario in dict.fromkeys(r["scenario"] for r in rows):
        sel = [r for r in rows if r["scenario"] == scenario]
        out.append(f"\n{scenario}\n\n| variant | seeds | " + " | ".join(keys) + " |")
        out.append("|---" * (len(keys) + 2) + "|")
        for v in dict.fromkeys(r["variant"] for r in sel):
            rs = [r for r in sel if r["variant"] == v]
            cells = []
            for k in keys:
                x = np.array([np.nan if r.get(k) is None else r[k] for r in rs], float)
                cells.append(_cell(x))
            seeds = ",".join(str(r["seed"]) for r in rs)
            out.append(f"| {v} | {seeds} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def ratio_table(path: Path, reference: str = "fusion detections (central)") -> str:
    """Per seed, each variant's multi-camera online IDF1 over ``reference``'s (same seed)."""
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    ref = {r["seed"]: r["multicam_online_idf1"] for r in rows if r["variant"] == reference}
    seeds = sorted(ref)
    if not seeds:
        return f"no {reference!r} runs in {path}"
    out = ["| variant | " + " | ".join(f"seed {s}" for s in seeds) + " | mean |"]
    out.append("|---" * (len(seeds) + 2) + "|")
    for v in dict.fromkeys(r["variant"] for r in rows):
        got = {
            r["seed"]: r["multicam_online_idf1"] / ref[r["seed"]]
            for r in rows
            if r["variant"] == v and r["seed"] in ref
        }
        if len(got) != len(seeds):
            continue
        cells = [f"{100 * got[s]:.1f} %" for s in seeds]
        out.append(
            f"| {v} | " + " | ".join(cells) + f" | {100 * np.mean(list(got.values())):.1f} % |"
        )
    return "\n".join(out)


BIAS = "sensors[0].platform.pose_error.bias_sigma"
YAW = "sensors[0].platform.pose_error.yaw_sigma"


def sweep_summary(df, metric: str):  # type: ignore[no-untyped-def]
    """Mean and 95 % CI half-width of ``metric`` over seeds per (policy, bias σ, yaw σ)."""
    from scipy import stats

    g = df[df["status"] == "ok"].groupby(["fusion.policy", BIAS, YAW])[metric]
    out = g.agg(["mean", "std", "count"]).reset_index()
    t = stats.t.ppf(0.975, np.maximum(out["count"] - 1, 1))
    out["ci"] = t * out["std"] / np.sqrt(out["count"])
    return out


def monotone_report(summ) -> list[str]:  # type: ignore[no-untyped-def]
    """Lines saying, per policy and axis, whether the seed-mean falls as the error grows."""
    lines = []
    for pol, sp in summ.groupby("fusion.policy"):
        for axis, other in ((BIAS, YAW), (YAW, BIAS)):
            for val, row in sp.groupby(other):
                m = row.sort_values(axis)["mean"].to_numpy()
                ok = bool(np.all(np.diff(m) <= 0))
                name = "GNSS bias" if axis == BIAS else "yaw"
                lines.append(
                    f"{pol}: along {name} at {'yaw' if axis == BIAS else 'GNSS'} {val:g}: "
                    + " > ".join(f"{x:.3f}" for x in m)
                    + (" (monotone)" if ok else " (NOT monotone)")
                )
    return lines


def sweep_figure(summ, metric: str, png: Path) -> None:  # type: ignore[no-untyped-def]
    """One panel per policy: ``metric`` against GNSS bias σ, one line per yaw σ (± 95 % CI)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pols = sorted(summ["fusion.policy"].unique())
    fig, axes = plt.subplots(1, len(pols), figsize=(5 * len(pols), 3.8))
    for ax, pol in zip(np.atleast_1d(axes), pols, strict=True):
        sp = summ[summ["fusion.policy"] == pol]
        for yaw, row in sp.groupby(YAW):
            row = row.sort_values(BIAS)
            ax.errorbar(
                row[BIAS],
                row["mean"],
                yerr=row["ci"],
                marker="o",
                capsize=3,
                label=f"yaw σ {yaw:g}°",
            )
        ax.set_xscale("symlog", linthresh=0.5)
        ax.set_xticks([0, 0.5, 2, 5], ["0", "0.5", "2", "5"])
        ax.set_xlabel("GNSS bias σ per axis (m)")
        ax.set_title(f"policy: {pol}")
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].set_ylabel(metric.replace("_", " "))
    np.atleast_1d(axes)[0].legend()
    fig.suptitle("plaza_overlap: multi-camera identity against pose error (mean ± 95 % CI)")
    fig.tight_layout()
    fig.savefig(png, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--scenario", choices=sorted(N_SENSORS))
    ap.add_argument("--variant", action="append", help="run only these variants")
    ap.add_argument("--seeds", type=int, nargs="+", default=[3, 4, 5])
    ap.add_argument("--out", type=Path)
    ap.add_argument("--table", type=Path)
    ap.add_argument("--ratio", type=Path, help="per-seed online IDF1 / the detections policy's")
    ap.add_argument("--sweep", type=Path, help="exported pose_error sweep folder")
    ap.add_argument("--figure", type=Path, help="with --sweep: write this PNG")
    ap.add_argument("--metric", default="multicam_idf1", help="with --sweep: the metric")
    ap.add_argument(
        "--set",
        dest="extra",
        action="append",
        default=[],
        help="extra override for every run (e.g. fusion.policy=none)",
    )
    args = ap.parse_args()
    if args.table:
        print(table(args.table))
        return
    if args.ratio:
        print(ratio_table(args.ratio))
        return
    if args.sweep:
        import pandas as pd

        summ = sweep_summary(pd.read_parquet(args.sweep / "results.parquet"), args.metric)
        print(summ.to_string(index=False))
        print("\n".join(monotone_report(summ)))
        if args.figure:
            sweep_figure(summ, args.metric, args.figure)
        return
    for seed in args.seeds:
        for name, overrides in variants(args.scenario).items():
            if args.variant and name not in args.variant:
                continue
            row = run_one(args.scenario, name, [*args.extra, *overrides], seed)
            row["extra"] = args.extra
            with args.out.open("a", encoding="utf-8") as fh:
                fh.write(json.dumps(row) + "\n")
            print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
