"""Markdown table of the channel-rate study: IDF1 (online, final) against the shared channel's rate.

Usage::

    python scripts/channel_rate_table.py SWEEP_DIR [NONE_SWEEP_DIR]

Reads every run folder of the sweeps (``runs/*/scenario.yaml`` and ``metrics.json``) and prints,
per (policy, channel rate), the mean ± standard deviation over seeds of the multi-camera IDF1
with the labels at the end of the run (final) and as they were online, the network delivery
ratio, the mean channel utilisation and the bytes on air per node per second.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import yaml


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
                "rate": medium["rate_bps"] / 1e6 if medium.get("kind") == "shared" else np.nan,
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
    def ms(x: pd.Series) -> str:
        x = x.dropna()
        if not len(x):
            return ""
        return f"{x.mean():.3f} ± {x.std(ddof=1):.3f}" if len(x) > 1 else f"{x.mean():.3f}"

    lines = [
        "| scenario | policy | rate (Mbit/s) | seeds | IDF1 online | IDF1 final "
        "| delivery ratio | channel busy | kB/node/s |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    keys = ["scenario", "policy", "rate"]
    for (scenario, policy, rate), g in df.groupby(keys, dropna=False, sort=True):
        r = "—" if np.isnan(rate) else f"{rate:g}"
        lines.append(
            f"| {scenario} | {policy} | {r} | {len(g)} | {ms(g['idf1_online'])} "
            f"| {ms(g['idf1_final'])} | {ms(g['delivery'])} | {ms(g['util'])} "
            f"| {g['kB_node_s'].mean():.2f} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    frames = [collect(Path(p)) for p in sys.argv[1:]]
    print(table(pd.concat(frames, ignore_index=True)))
