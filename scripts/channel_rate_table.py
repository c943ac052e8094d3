"""Markdown table of the channel-rate study: IDF1 (online, final) against the shared channel's rate.

Usage::

    python scripts/channel_rate_table.py SWEEP_DIR [NONE_SWEEP_DIR]

Reads every run folder of the sweeps (``runs/*/scenario.yaml`` and ``metrics.json``) and prints,
per (policy, channel rate), the mean ± standard deviation over seeds of the multi-camera IDF1
(percent) with the labels at the end of the run (final) and as they were online, the delivery
ratio, the mean channel utilisation and the bytes on air per node per second; settings with
fewer than five seeds are left out (and named).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml


def _rate(s: dict) -> float:
    """The shared channel's rate, else the default link rate (NaN if unlimited), bit/s."""
    medium = s["network"].get("medium", {})
    if medium.get("kind") == "shared":
        return float(medium["rate_bps"])
    rate = s["network"].get("link", {}).get("rate_bps")
    return np.nan if rate is None or s["fusion"]["policy"] == "none" else float(rate)


def collect(sweep: Path) -> pd.DataFrame:
    """One row per run: policy, rate (Mbit/s, NaN without a shared channel), seed, figures."""
    rows = []
    for run in sorted((sweep / "runs").iterdir()):
        m_path = run / "metrics.json"
        if not m_path.is_file():
            continue
        s = yaml.safe_load((run / "scenario.yaml").read_text())
        m = json.loads(m_path.read_text())
        net = m.get("network", {})
        medium = s["network"].get("medium", {})
        rows.append(
            {
                "scenario": s.get("name", sweep.name),
                "policy": s["fusion"]["policy"],
                "channel": medium.get("kind", "independent"),
                "rate": _rate(s) / 1e6,
                "seed": s["seed"],
                "idf1_final": m["multicam"]["IDF1"],
                "idf1_online": m.get("multicam_online", {}).get("IDF1", np.nan),
                "delivery": net.get("delivery_ratio", np.nan),
                "util": (net.get("medium") or {}).get("utilisation_mean", np.nan),
                "kB_node_s": net.get("bytes_on_air_per_node_per_s_mean", 0.0) / 1e3,
            }
        )
    return pd.DataFrame(rows)


def table(df: pd.DataFrame) -> str:
    def ms(x: pd.Series, scale: float = 1.0, digits: int = 2) -> str:
        x = x.dropna() * scale
        if not len(x):
            return ""
        if len(x) == 1:
            return f"{x.mean():.{digits}f}"
        return f"{x.mean():.{digits}f} ± {x.std(ddof=1):.{digits}f}"

    lines = [
        "| scenario | policy | channel | rate (Mbit/s) | seeds | IDF1 online (%) | IDF1 final (%) "
        "| delivery ratio | channel busy | kB/node/s |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    keys = ["scenario", "policy", "channel", "rate"]
    for (scenario, policy, channel, rate), g in df.groupby(keys, dropna=False, sort=True):
        r = "—" if np.isnan(rate) else f"{rate:g}"
        lines.append(
            f"| {scenario} | {policy} | {channel} | {r} | {len(g)} "
            f"| {ms(g['idf1_online'], 100, 1)} | {ms(g['idf1_final'], 100, 1)} "
            f"| {ms(g['delivery'])} | {ms(g['util'])} "
            f"| {g['kB_node_s'].mean():.2f} |"
        )
    return "\n".join(lines)


MIN_SEEDS = 5


if __name__ == "__main__":
    runs = pd.concat([collect(Path(p)) for p in sys.argv[1:]], ignore_index=True)
    keys = ["scenario", "policy", "channel", "rate"]
    seeds = runs.groupby(keys, dropna=False)["seed"].transform("nunique")
    print(table(runs[seeds >= MIN_SEEDS]))
    left = runs[seeds < MIN_SEEDS].groupby(keys, dropna=False).size()
    for (scenario, policy, channel, rate), n in left.items():
        print(f"\n(left out: {scenario} {policy} {channel} {rate:g} Mbit/s, {n} seeds only)")
