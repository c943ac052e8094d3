"""Summary figures of sweeps and re-ID studies (PNG and PDF, matplotlib without pyplot state).

Every function takes a pandas DataFrame with documented columns (one row per run unless said
otherwise), draws one figure and writes ``<out>.png`` and ``<out>.pdf``; it returns the paths
written. Curves show the mean over seeds with a shaded 95 % t-interval
(:func:`analysis.stats.seed_summary`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from analysis.stats import seed_summary

DPI = 150


def new_figure(width: float = 6.4, height: float = 4.2) -> tuple[Figure, Axes]:
    """A figure with one axes, attached to the Agg canvas (no pyplot, no global state)."""
    fig = Figure(figsize=(width, height), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.grid(True, alpha=0.3)
    return fig, ax


def save_figure(fig: Figure, out: str | Path) -> list[Path]:
    """Write ``out`` as PNG and PDF (any suffix of ``out`` is replaced); returns the paths."""
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    paths = [out.with_suffix(".png"), out.with_suffix(".pdf")]
    for path in paths:
        fig.savefig(path)
    return paths


def _require(df: pd.DataFrame, columns: list[str], what: str) -> None:
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise KeyError(f"{what}: missing column(s) {', '.join(missing)}")
    if len(df) == 0:
        raise ValueError(f"{what}: no rows to plot")


def _curve(ax: Axes, summary: pd.DataFrame, x: str, label: str, color: str) -> None:
    """Mean line with markers, a shaded interval and error bars (visible on single points),
    sorted by x."""
    s = summary.sort_values(x)
    ax.plot(s[x], s["mean"], marker="o", color=color, label=label)
    ax.fill_between(s[x], s["lo"], s["hi"], color=color, alpha=0.2, linewidth=0)
    err = np.vstack([s["mean"] - s["lo"], s["hi"] - s["mean"]]).clip(min=0.0)
    ax.errorbar(s[x], s["mean"], yerr=err, fmt="none", ecolor=color, capsize=3, linewidth=1)


def plot_accuracy_vs_bandwidth(
    df: pd.DataFrame, out: str | Path, *, metric: str = "IDF1"
) -> list[Path]:
    """Multi-camera accuracy against bytes per node per second, one curve per sharing policy.

    Parameters
    ----------
    df : pandas.DataFrame
        One row per run with columns ``policy`` (str, e.g. ``mean``), ``setting`` (str, the
        label of the point, e.g. ``T=10``), ``seed``, ``bytes_per_node_s`` (float, bytes per
        node per second) and ``metric`` (float in [0, 1]).
    out : str or Path
        Output path without suffix.
    metric : str
        Column plotted on the y axis.

    Returns
    -------
    list of Path
    """
    _require(df, ["policy", "setting", "bytes_per_node_s", metric], "accuracy vs bandwidth")
    fig, ax = new_figure()
    acc = seed_summary(df, ["policy", "setting"], metric)
    bw = seed_summary(df, ["policy", "setting"], "bytes_per_node_s")
    acc["bytes_per_node_s"] = bw["mean"].to_numpy()
    colors = _colors(len(acc["policy"].unique()))
    for color, (policy, part) in zip(colors, acc.groupby("policy", sort=True), strict=True):
        _curve(ax, part, "bytes_per_node_s", str(policy), color)
        for _, row in part.iterrows():
            ax.annotate(
                str(row["setting"]),
                (row["bytes_per_node_s"], row["mean"]),
                textcoords="offset points",
                xytext=(4, 4),
                fontsize=7,
                color=color,
            )
    if (acc["bytes_per_node_s"] > 0).all():
        ax.set_xscale("log")
    ax.set_xlabel("bytes per node per second (B/s)")
    ax.set_ylabel(f"multi-camera {metric}")
    ax.set_title(f"{metric} against communication (mean ± 95 % CI over seeds)", fontsize=10)
    ax.legend(title="sharing policy", fontsize=8)
    return save_figure(fig, out)


def plot_metric_vs_factor(
    df: pd.DataFrame,
    out: str | Path,
    *,
    factor: str,
    xlabel: str,
    group: str = "topology",
    metric: str = "IDF1",
    x_scale: float = 1.0,
    log_x: bool = False,
    title: str | None = None,
    legend_title: str | None = None,
) -> list[Path]:
    """A metric against a swept factor, one curve per group (e.g. per topology).

    Parameters
    ----------
    df : pandas.DataFrame
        One row per run with columns ``group``, ``factor``, ``seed`` and ``metric``.
    out : str or Path
        Output path without suffix.
    factor : str
        Column on the x axis.
    xlabel : str
        Axis label with units.
    group : str
        Column giving one curve per value.
    metric : str
        Column on the y axis.
    x_scale : float
        Multiplier applied to ``factor`` for display (e.g. 1000 for s -> ms).
    log_x : bool
        Logarithmic x axis (only if every x value is positive).
    title : str, optional
        Figure title; default ``"<metric> against <xlabel>"``.
    legend_title : str, optional
        Legend title; default ``group``.

    Returns
    -------
    list of Path
    """
    _require(df, [group, factor, metric], f"{metric} vs {factor}")
    summary = seed_summary(df, [group, factor], metric)
    summary[factor] = summary[factor] * x_scale
    fig, ax = new_figure()
    colors = _colors(len(summary[group].unique()))
    for color, (name, part) in zip(colors, summary.groupby(group, sort=True), strict=True):
        _curve(ax, part, factor, str(name), color)
    if log_x and (summary[factor] > 0).all():
        ax.set_xscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(f"multi-camera {metric}")
    name = title or f"{metric} against {xlabel.split(' (')[0]}"
    ax.set_title(f"{name} (mean ± 95 % CI over seeds)", fontsize=10)
    ax.legend(title=legend_title or group, fontsize=8)
    return save_figure(fig, out)


def plot_idf1_vs_loss(df: pd.DataFrame, out: str | Path) -> list[Path]:
    """IDF1 against packet loss rate per topology; columns ``topology, loss, seed, IDF1``."""
    return plot_metric_vs_factor(df, out, factor="loss", xlabel="packet loss rate (fraction)")


def plot_idf1_vs_latency(df: pd.DataFrame, out: str | Path) -> list[Path]:
    """IDF1 against link latency per topology; columns ``topology, latency_s, seed, IDF1``."""
    return plot_metric_vs_factor(
        df, out, factor="latency_s", xlabel="link latency (ms)", x_scale=1000.0, log_x=True
    )


def plot_rank1_bars(df: pd.DataFrame, out: str | Path) -> list[Path]:
    """Rank-1 accuracy per gallery representation, gallery sizes above the bars (paper Fig. 3).

    Parameters
    ----------
    df : pandas.DataFrame
        One row per (sequence, representation) with columns ``sequence`` (str),
        ``representation`` (str, in display order), ``rank1`` (float in [0, 1]) and
        ``gallery_size`` (int, stored features).
    out : str or Path
        Output path without suffix.

    Returns
    -------
    list of Path
    """
    _require(df, ["sequence", "representation", "rank1", "gallery_size"], "rank-1 bars")
    reps = list(dict.fromkeys(df["representation"]))
    seqs = list(dict.fromkeys(df["sequence"]))
    width = 0.8 / len(seqs)
    fig, ax = new_figure(max(6.4, 0.9 * len(reps) + 1.5), 4.2)
    x = np.arange(len(reps))
    for k, (seq, color) in enumerate(zip(seqs, _colors(len(seqs)), strict=True)):
        part = df[df["sequence"] == seq].set_index("representation").reindex(reps)
        pos = x - 0.4 + width * (k + 0.5)
        heights = 100.0 * part["rank1"].to_numpy(dtype=float)
        ax.bar(pos, heights, width=width * 0.95, color=color, label=str(seq))
        for p, h, n in zip(pos, heights, part["gallery_size"], strict=True):
            if np.isfinite(h):
                ax.text(
                    p,
                    h + 0.5,
                    f"{int(n)}",
                    ha="center",
                    va="bottom",
                    fontsize=6,
                    rotation=90 if len(seqs) > 1 else 0,
                )
    low = np.nanmin(100.0 * df["rank1"].to_numpy(dtype=float))
    ax.set_ylim(max(0.0, np.floor(low / 10.0) * 10.0 - 10.0), 105.0)
    ax.set_xticks(x, reps, rotation=30, ha="right")
    ax.set_xlabel("gallery representation")
    ax.set_ylabel("rank-1 accuracy (%)")
    ax.set_title("re-ID rank-1 (numbers: gallery size in features)", fontsize=10)
    fig.legend(loc="outside upper right", ncols=len(seqs), fontsize=8)
    return save_figure(fig, out)


def _colors(n: int) -> list[str]:
    """``n`` distinguishable colours from the tab10 cycle."""
    base = ["C0", "C1", "C2", "C3", "C4", "C5", "C6", "C7", "C8", "C9"]
    return [base[k % len(base)] for k in range(n)]
