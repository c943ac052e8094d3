"""The ``pareto`` figure: per policy, the Pareto frontier of IDF1 against bytes per node per second.

One panel per metric (online and final multi-camera IDF1 when both are given). In each panel,
for every sharing policy:

- every setting's mean over seeds is a faint dot (the cloud of operating points);
- the policy's **frontier** (:func:`analysis.frontier.pareto_frontier` of the setting means)
  is a line through its non-dominated settings, with a **seed band**: the 95 % interval over
  seeds of each frontier setting's IDF1 (logit-transformed, so within [0, 1]);
- a policy that sends nothing (all settings at 0 bytes, e.g. ``none``) cannot sit on a log
  axis and is drawn as a dotted horizontal line with its band.

A dashed black line marks ``fraction`` × the best mean IDF1 of the reference policy (the first
of ``references`` present: ``central``, else ``detections``), the level the bytes-to-95 %
figure asks each frontier to reach. The x axis is logarithmic.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

from analysis.frontier import pareto_frontier
from analysis.plots import DPI, save_figure
from analysis.stats import seed_summary

BYTES = "bytes_per_node_s"
REFERENCES = ("central", "detections")


def _summary(df: pd.DataFrame, metric: str) -> pd.DataFrame:
    """Per (policy, setting): mean and interval of ``metric`` and mean bytes over seeds."""
    acc = seed_summary(df, ["policy", "setting"], metric)
    bw = seed_summary(df, ["policy", "setting"], BYTES)
    return acc.assign(bytes=bw["mean"].to_numpy())


def _reference(acc: pd.DataFrame, references: tuple[str, ...]) -> tuple[str, float] | None:
    for name in references:
        part = acc[acc["policy"] == name]
        if len(part) and np.isfinite(part["mean"]).any():
            return name, float(part["mean"].max())
    return None


def _policy(ax: Axes, part: pd.DataFrame, label: str, color: str) -> None:
    """One policy's cloud, frontier and band (or a flat line for a 0-byte policy)."""
    part = part[np.isfinite(part["mean"])]
    sending = part[part["bytes"] > 0]
    if len(sending) == 0:
        best = part.loc[part["mean"].idxmax()]
        ax.axhline(best["mean"], color=color, linestyle=":", label=f"{label} (0 B/s)")
        ax.axhspan(best["lo"], best["hi"], color=color, alpha=0.12, linewidth=0)
        return
    ax.scatter(sending["bytes"], sending["mean"], s=10, color=color, alpha=0.35, linewidths=0)
    front = sending.iloc[pareto_frontier(sending["bytes"].to_numpy(), sending["mean"].to_numpy())]
    ax.plot(front["bytes"], front["mean"], marker="o", markersize=4, color=color, label=label)
    ax.fill_between(front["bytes"], front["lo"], front["hi"], color=color, alpha=0.2, linewidth=0)
    if len(front) == 1:  # a band needs two points: show the interval as an error bar
        err = np.array([[front["mean"].iloc[0] - front["lo"].iloc[0]],
                        [front["hi"].iloc[0] - front["mean"].iloc[0]]])  # fmt: skip
        ax.errorbar(front["bytes"], front["mean"], yerr=err.clip(min=0), fmt="none",
                    ecolor=color, capsize=3, linewidth=1)  # fmt: skip


def _panel(
    ax: Axes, df: pd.DataFrame, metric: str, title: str, references: tuple[str, ...],
    fraction: float,
) -> None:  # fmt: skip
    acc = _summary(df, metric)
    policies = sorted(acc["policy"].unique())
    colors = [f"C{i % 10}" for i in range(len(policies))]
    for color, policy in zip(colors, policies, strict=True):
        _policy(ax, acc[acc["policy"] == policy], str(policy), color)
    ref = _reference(acc, references)
    if ref is not None:
        name, best = ref
        level = fraction * best
        ax.axhline(level, color="black", linestyle="--", linewidth=1,
                   label=f"{fraction:.0%} of the best mean of {name}")  # fmt: skip
        ax.annotate(f"{level:.3f}", (0.01, level), xycoords=("axes fraction", "data"),
                    xytext=(0, 3), textcoords="offset points", fontsize=7)  # fmt: skip
    if (acc["bytes"] > 0).any():
        ax.set_xscale("log")
        # plain labels at 10^k (1, 2, 5 × 10^k within two decades): never overlapping
        positive = acc.loc[acc["bytes"] > 0, "bytes"]
        wide = positive.max() > 100 * positive.min()
        ax.xaxis.set_major_locator(LogLocator(subs=(1.0,) if wide else (1.0, 2.0, 5.0)))
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("bytes per node per second (B/s, log)")
    ax.set_ylabel(title)
    ax.set_title(f"{title}: Pareto frontier per policy", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)


def plot_pareto(
    df: pd.DataFrame,
    out: str | Path,
    *,
    metrics: list[tuple[str, str]],
    references: tuple[str, ...] = REFERENCES,
    fraction: float = 0.95,
) -> list[Path]:
    """Draw the ``pareto`` figure (module docstring).

    Parameters
    ----------
    df : pandas.DataFrame
        One row per run: ``policy`` (str), ``setting`` (str, the run's other swept values),
        ``seed``, ``bytes_per_node_s`` (B/s) and every metric column (IDF1, 0..1).
    out : str or Path
        Output path without suffix (PNG and PDF are written).
    metrics : list of (str, str)
        ``(column, axis title)`` per panel, e.g. ``[("multicam_online_idf1", "online IDF1")]``.
    references : tuple of str
        Candidate reference policies, first present wins.
    fraction : float
        Height of the reference line as a fraction of the reference's best mean.

    Returns
    -------
    list of Path
        The PNG and the PDF.
    """
    needed = ["policy", "setting", "seed", BYTES, *(m for m, _ in metrics)]
    missing = [c for c in needed if c not in df.columns]
    if missing:
        raise KeyError(f"pareto: missing column(s) {', '.join(missing)}")
    if len(df) == 0 or not metrics:
        raise ValueError("pareto: no rows or no metric to plot")
    fig = Figure(figsize=(5.2 * len(metrics), 4.2), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(1, len(metrics), squeeze=False, sharey=True)[0]
    for ax, (metric, title) in zip(axes, metrics, strict=True):
        _panel(ax, df, metric, title, references, fraction)
    handles, labels = axes[0].get_legend_handles_labels()
    for ax in axes[1:]:  # a policy present in one panel only still gets its entry
        for h, lab in zip(*ax.get_legend_handles_labels(), strict=True):
            if lab not in labels:
                handles.append(h)
                labels.append(lab)
    fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 4),
               fontsize=7)  # fmt: skip
    n_seeds = df["seed"].nunique()
    fig.suptitle(f"IDF1 against bandwidth (means over {n_seeds} seeds; bands: 95 % CI)",
                 fontsize=10)  # fmt: skip
    return save_figure(fig, out)
