"""Markdown reports of a run folder or of a sweep folder (tables and figures).

- **Run** (a folder with ``scenario.yaml`` and ``truth.parquet``): multi-camera and per-camera
  metrics (from ``metrics.json`` when present, else computed), the network figures of
  ``metrics.json``, the top-down view (and optionally its animation).
- **Sweep** (a folder whose sub-folders, up to three levels down, are runs): one row per run
  with the swept scenario keys (the keys whose values differ between runs), multi-camera
  metrics and bytes per node per second; a table of means and 95 % intervals over seeds per
  setting; accuracy-vs-bandwidth, IDF1-vs-loss and IDF1-vs-latency figures when the swept
  keys allow them.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from analysis.plots import plot_accuracy_vs_bandwidth, plot_metric_vs_factor
from analysis.run_metrics import compute_run_metrics
from analysis.stats import seed_summary

RUN_COLUMNS = ("IDF1", "IDP", "IDR", "MOTA", "MOTP", "FP", "FN", "IDSW")
POLICY_KEY = "fusion.policy"
LOSS_KEY = "network.link.loss.p"
LATENCY_KEY = "network.link.latency"
TOPOLOGY_KEY = "network.topology.kind"
_NOT_SWEPT = {"seed", "name", "description"}


class ReportError(ValueError):
    """A folder that is neither a run nor a sweep, or a run that cannot be read."""


COUNT_COLUMNS = frozenset(
    {"FP", "FN", "IDSW", "Frag", "MT", "PT", "ML", "IDTP", "IDFP", "IDFN", "TP", "GT_IDs",
     "Dets", "GT_Dets", "Cameras", "n", "seed", "messages", "dropped", "bytes"}
)  # fmt: skip
"""Columns holding counts: printed as integers even when pandas made them floats (NaN rows)."""


def markdown_table(df: pd.DataFrame, index: bool = True, digits: int = 4) -> str:
    """A GitHub Markdown table; floats with ``digits`` decimals, ints and counts as ints."""
    frame = df.reset_index() if index else df
    cols = [str(c) for c in frame.columns]

    def cell(v: object, col: str) -> str:
        if isinstance(v, float | np.floating):
            if not np.isfinite(v):
                return ""
            if col in COUNT_COLUMNS and float(v).is_integer():
                return str(int(v))
            return f"{v:.{digits}f}"
        return str(v)

    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += [
        "| " + " | ".join(cell(v, c) for v, c in zip(row, cols, strict=True)) + " |"
        for row in frame.itertuples(index=False)
    ]
    return "\n".join(lines)


def is_run_dir(path: Path) -> bool:
    """Whether ``path`` is a run folder."""
    return (path / "scenario.yaml").is_file() and (path / "truth.parquet").is_file()


def _load_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
    except json.JSONDecodeError as exc:
        raise ReportError(f"{path.name}:{exc.lineno}: invalid JSON ({exc.msg})") from exc


def run_metrics(run_dir: Path) -> dict:
    """``metrics.json`` of a run if it has camera metrics, else computed from the tables."""
    metrics = _load_json(run_dir / "metrics.json")
    if not metrics.get("cameras"):
        metrics = {**metrics, **compute_run_metrics(run_dir)}
    return metrics


def _scalars(d: dict, prefix: str = "") -> dict[str, object]:
    """Flatten nested dicts to dotted keys, keeping scalars only."""
    out: dict[str, object] = {}
    for key, value in d.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(_scalars(value, f"{name}."))
        elif isinstance(value, str | int | float | bool) or value is None:
            out[name] = value
    return out


def write_run_report(
    run_dir: str | Path, out_dir: str | Path | None = None, *, animate: bool = False
) -> Path:
    """Write ``report.md`` (and its figures) for one run; returns the report path."""
    from analysis.topdown import plot_topdown

    run_dir = Path(run_dir)
    out = Path(out_dir) if out_dir else run_dir / "report"
    out.mkdir(parents=True, exist_ok=True)
    scenario = yaml.safe_load((run_dir / "scenario.yaml").read_text(encoding="utf-8")) or {}
    manifest = _load_json(run_dir / "manifest.json")
    metrics = run_metrics(run_dir)
    cams = pd.DataFrame.from_dict(metrics["cameras"], orient="index")
    cams.index.name = "camera"
    multi = pd.DataFrame([metrics["multicam"]], index=pd.Index(["all cameras"], name="scope"))
    parts = [
        f"# Run report: {scenario.get('name', run_dir.name)}",
        "",
        f"Seed {scenario.get('seed')}, {scenario.get('duration')} s simulated, "
        f"{len(scenario.get('sensors', []))} sensors, fusion policy "
        f"`{scenario.get('fusion', {}).get('policy')}`"
        + (f", wall time {manifest['wall_time_s']} s." if "wall_time_s" in manifest else "."),
        "",
        "## Multi-camera tracking (global ids over (camera, frame))",
        "",
        markdown_table(multi),
        "",
        "## Per camera (local track ids)",
        "",
        markdown_table(cams),
    ]
    network = _scalars(metrics.get("network", {}))
    if network:
        table = pd.DataFrame({"value": list(network.values())}, index=list(network))
        table.index.name = "network figure"
        parts += ["", "## Network", "", markdown_table(table)]
    parts += _network_figures(run_dir, scenario, metrics, out)
    plot_topdown(run_dir, out / "topdown")
    parts += ["", "## Top-down view", "", "![top-down view](topdown.png)"]
    if animate:
        from analysis.animation import animate_topdown

        animate_topdown(run_dir, out / "topdown")
        parts += ["", "![animation](topdown.gif)"]
    report = out / "report.md"
    report.write_text("\n".join(parts) + "\n", encoding="utf-8")
    return report


def _network_figures(run_dir: Path, scenario: dict, metrics: dict, out: Path) -> list[str]:
    """Per-link bytes, connectivity over time (range topologies), channel utilisation."""
    from analysis.network_figures import (
        plot_channel_utilisation,
        plot_connectivity,
        plot_link_bytes,
    )

    nodes = [str(s["id"]) for s in scenario.get("sensors", [])]
    lines: list[str] = []
    path = run_dir / "messages.parquet"
    if path.is_file() and plot_link_bytes(pd.read_parquet(path), nodes, out / "link_bytes"):
        lines.append("![bytes on air per link](link_bytes.png)")
    topo = scenario.get("network", {}).get("topology", {})
    plat = run_dir / "platforms.parquet"
    if topo.get("kind") == "range" and plat.is_file():
        cols = ["time", "sensor", "x", "y", "z"]
        drawn = plot_connectivity(
            pd.read_parquet(plat, columns=cols), float(topo["range_m"]), out / "connectivity"
        )
        if drawn:
            lines.append("![connectivity over time](connectivity.png)")
    medium = metrics.get("network", {}).get("medium")
    if isinstance(medium, dict) and plot_channel_utilisation(medium, out / "channel"):
        lines.append("![shared channel per node](channel.png)")
    return ["", "## Network figures", "", *lines] if lines else []


def find_runs(sweep_dir: Path, depth: int = 3) -> list[Path]:
    """Run folders below ``sweep_dir`` (at most ``depth`` levels down), sorted."""
    runs: list[Path] = []
    level = [sweep_dir]
    for _ in range(depth):
        level = [p for d in level for p in sorted(d.iterdir()) if p.is_dir()]
        runs += [p for p in level if is_run_dir(p)]
        level = [p for p in level if not is_run_dir(p)]
    return sorted(runs)


def _bytes_per_node_s(run_dir: Path, metrics: dict, scenario: dict) -> float:
    """The network figure if ``metrics.json`` has one, else total bytes / nodes / duration."""
    network = _scalars(metrics.get("network", {}))
    for key in ("bytes_per_node_s", *sorted(network)):
        if "bytes_per_node" in key and isinstance(network.get(key), int | float):
            return float(network[key])
    path = run_dir / "messages.parquet"
    n_nodes = max(1, len(scenario.get("sensors", [])))
    duration = float(scenario.get("duration") or 1.0)
    if not path.is_file():
        return float("nan")
    return float(pd.read_parquet(path, columns=["bytes"])["bytes"].sum()) / n_nodes / duration


def collect_runs(sweep_dir: str | Path) -> tuple[pd.DataFrame, list[str]]:
    """One row per run of a sweep and the list of swept keys.

    Returns
    -------
    table : pandas.DataFrame
        Columns ``run, seed``, the swept keys, ``bytes_per_node_s`` and the multi-camera
        metrics of :data:`RUN_COLUMNS`.
    swept : list of str
        Dotted scenario keys whose values differ between runs (seed excluded).
    """
    runs = find_runs(Path(sweep_dir))
    if not runs:
        raise ReportError(f"{Path(sweep_dir)}: no run folders (scenario.yaml + truth.parquet)")
    records, settings = [], []
    for run in runs:
        scenario = yaml.safe_load((run / "scenario.yaml").read_text(encoding="utf-8")) or {}
        metrics = run_metrics(run)
        flat = {k: v for k, v in _scalars(scenario).items() if k not in _NOT_SWEPT}
        settings.append(flat)
        row = {"run": run.name, "seed": scenario.get("seed")}
        row["bytes_per_node_s"] = _bytes_per_node_s(run, metrics, scenario)
        row.update({k: metrics["multicam"].get(k) for k in RUN_COLUMNS})
        records.append(row)
    keys = sorted({k for s in settings for k in s})
    swept = [k for k in keys if len({repr(s.get(k)) for s in settings}) > 1]
    table = pd.DataFrame(records)
    for key in swept:
        table[key] = [s.get(key) for s in settings]
    return table[["run", "seed", *swept, "bytes_per_node_s", *RUN_COLUMNS]], swept


def _label(table: pd.DataFrame, keys: list[str]) -> pd.Series:
    if not keys:
        return pd.Series(["all"] * len(table), index=table.index)
    return (
        table[keys]
        .astype(str)
        .apply(lambda r: ", ".join(f"{k.split('.')[-1]}={v}" for k, v in r.items()), axis=1)
    )


def _sweep_figures(table: pd.DataFrame, swept: list[str], out: Path) -> list[str]:
    """Draw the figures the swept keys allow; returns Markdown image lines."""
    lines = []
    df = table.copy()
    df["policy"] = df[POLICY_KEY].astype(str) if POLICY_KEY in df else "run"
    df["setting"] = _label(df, [k for k in swept if k != POLICY_KEY])
    if df["bytes_per_node_s"].notna().any():
        plot_accuracy_vs_bandwidth(
            df.dropna(subset=["bytes_per_node_s"]), out / "accuracy_vs_bandwidth"
        )
        lines.append("![accuracy vs bandwidth](accuracy_vs_bandwidth.png)")
    group = TOPOLOGY_KEY if TOPOLOGY_KEY in swept else POLICY_KEY if POLICY_KEY in swept else None
    df["curve"] = df[group].astype(str) if group else "all runs"
    for key, name, xlabel, scale in (
        (LOSS_KEY, "idf1_vs_loss", "packet loss rate (fraction)", 1.0),
        (LATENCY_KEY, "idf1_vs_latency", "link latency (ms)", 1000.0),
    ):
        if key in swept:
            sub = df.rename(columns={key: "factor"})
            plot_metric_vs_factor(
                sub,
                out / name,
                factor="factor",
                xlabel=xlabel,
                x_scale=scale,
                group="curve",
                log_x=key == LATENCY_KEY,
                legend_title=group or "",
            )
            lines.append(f"![{name}]({name}.png)")
    return lines


def write_sweep_report(sweep_dir: str | Path, out_dir: str | Path | None = None) -> Path:
    """Write ``report.md`` (and its figures) for a sweep folder; returns the report path."""
    sweep_dir = Path(sweep_dir)
    out = Path(out_dir) if out_dir else sweep_dir / "report"
    out.mkdir(parents=True, exist_ok=True)
    table, swept = collect_runs(sweep_dir)
    summary = None
    if swept:
        parts = []
        for metric in ("IDF1", "MOTA", "bytes_per_node_s"):
            s = seed_summary(table, swept, metric).rename(
                columns={"mean": metric, "lo": f"{metric} lo", "hi": f"{metric} hi"}
            )
            parts.append(s.drop(columns="n") if parts else s)
        summary = pd.concat([parts[0], *(p.drop(columns=swept) for p in parts[1:])], axis=1)
    lines = [
        f"# Sweep report: {sweep_dir.name}",
        "",
        f"{len(table)} runs; swept keys: {', '.join(f'`{k}`' for k in swept) or 'none'}.",
        "",
    ]
    if summary is not None:
        lines += [
            "## Mean and 95 % interval over seeds",
            "",
            markdown_table(summary, index=False),
            "",
        ]
    lines += ["## Runs (multi-camera metrics)", "", markdown_table(table, index=False), ""]
    figures = _sweep_figures(table, swept, out)
    if figures:
        lines += ["## Figures", "", *figures]
    report = out / "report.md"
    report.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return report


def write_report(
    path: str | Path, out_dir: str | Path | None = None, *, animate: bool = False
) -> Path:
    """Report of a run folder or a sweep folder (detected from its contents)."""
    path = Path(path)
    if not path.is_dir():
        raise ReportError(f"{path}: not a folder")
    if is_run_dir(path):
        return write_run_report(path, out_dir, animate=animate)
    return write_sweep_report(path, out_dir)
