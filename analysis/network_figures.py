"""Network figures of one run: per-link bytes, connectivity over time, channel utilisation.

Each function reads run outputs (tables, ``metrics.json``, the resolved scenario), draws
one figure with :func:`analysis.plots.new_figure` and writes ``<out>.png`` and
``<out>.pdf``; it returns the paths written, or ``[]`` when the run has nothing to show.

- :func:`link_bytes_matrix` / :func:`plot_link_bytes`: bytes put on air on each directed
  link ``via → dst`` (each receiver of a broadcast counts the full message; a retried
  unicast counts every attempt; copies that never went on air count nothing).
- :func:`connectivity_over_time` / :func:`plot_connectivity`: for range topologies, from
  the platform positions of ``platforms.parquet``, the links closer than ``range_m``
  (3-D) at each sample time, the number of connected components and node degrees.
- :func:`plot_channel_utilisation`: per node, the fraction of time it sensed the shared
  channel busy, its own airtime, and its collision rate (``metrics.json →
  network.medium``).
"""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import numpy as np
import pandas as pd
from scipy.spatial import cKDTree

from analysis.plots import new_figure, save_figure


def link_bytes_matrix(messages: pd.DataFrame, nodes: list[str]) -> pd.DataFrame:
    """Bytes on air per directed link: rows are transmitters (``via``), columns receivers.

    Parameters
    ----------
    messages : pandas.DataFrame
        The ``messages`` table (``src, dst, bytes`` and, when present, ``via``, ``tx``,
        ``attempts``).
    nodes : list of str
        Row and column order; links with other ends are left out.

    Returns
    -------
    pandas.DataFrame, shape (n, n)
        Integer bytes, 0 where nothing was sent.
    """
    m = messages
    via = m["via"].where(m["via"].astype(str) != "", m["src"]) if "via" in m else m["src"]
    nbytes = m["bytes"].to_numpy(np.int64)
    if "attempts" in m:
        nbytes = nbytes * m["attempts"].to_numpy(np.int64)
    if "tx" in m:
        nbytes = np.where(m["tx"].to_numpy() >= 0, nbytes, 0)
    frame = pd.DataFrame({"via": via.astype(str), "dst": m["dst"].astype(str), "bytes": nbytes})
    table = frame.groupby(["via", "dst"])["bytes"].sum().unstack(fill_value=0)
    return table.reindex(index=nodes, columns=nodes, fill_value=0).astype(np.int64)


def plot_link_bytes(messages: pd.DataFrame, nodes: list[str], out: Path) -> list[Path]:
    """Heat map of :func:`link_bytes_matrix` (kB, log colour scale)."""
    if len(messages) == 0 or len(nodes) < 2:
        return []
    from matplotlib.colors import LogNorm

    mat = link_bytes_matrix(messages, nodes).to_numpy(np.float64) / 1000.0
    if not (mat > 0).any():
        return []
    size = min(3.5 + 0.35 * len(nodes), 12.0)
    fig, ax = new_figure(size + 1.2, size)
    ax.grid(False)
    shown = np.where(mat > 0, mat, np.nan)
    image = ax.imshow(shown, cmap="viridis", norm=LogNorm(vmin=np.nanmin(shown), vmax=mat.max()))
    ticks = np.arange(len(nodes))
    ax.set_xticks(ticks, nodes, rotation=90, fontsize=7)
    ax.set_yticks(ticks, nodes, fontsize=7)
    ax.set_xlabel("receiver (dst)")
    ax.set_ylabel("transmitter (via)")
    ax.set_title("bytes on air per link")
    fig.colorbar(image, ax=ax, label="kB (log scale; blank = none)")
    return save_figure(fig, out)


def connectivity_over_time(platforms: pd.DataFrame, range_m: float) -> pd.DataFrame:
    """Range-topology connectivity at each sample time of ``platforms``.

    Parameters
    ----------
    platforms : pandas.DataFrame
        ``time, sensor, x, y, z`` (m).
    range_m : float
        Link range, m (pairs closer than it are linked).

    Returns
    -------
    pandas.DataFrame
        One row per time: ``time, nodes, links, components, largest, degree_mean,
        degree_min, degree_max``.
    """
    rows = []
    for t, g in platforms.groupby("time", sort=True):
        pos = g[["x", "y", "z"]].to_numpy(np.float64)
        n = len(pos)
        pairs = cKDTree(pos).query_pairs(range_m, output_type="ndarray") if n > 1 else []
        graph = nx.empty_graph(n)
        graph.add_edges_from(map(tuple, np.asarray(pairs).reshape(-1, 2).tolist()))
        deg = np.array([d for _, d in graph.degree()], np.int64) if n else np.zeros(0, np.int64)
        comps = [len(c) for c in nx.connected_components(graph)]
        rows.append(
            {
                "time": float(t),
                "nodes": n,
                "links": graph.number_of_edges(),
                "components": len(comps),
                "largest": max(comps) if comps else 0,
                "degree_mean": float(deg.mean()) if n else np.nan,
                "degree_min": int(deg.min()) if n else 0,
                "degree_max": int(deg.max()) if n else 0,
            }
        )
    return pd.DataFrame(rows)


def plot_connectivity(platforms: pd.DataFrame, range_m: float, out: Path) -> list[Path]:
    """Components and node degree (mean, min–max band) against time."""
    if len(platforms) == 0:
        return []
    c = connectivity_over_time(platforms, range_m)
    fig, ax = new_figure(7.0, 3.8)
    ax.step(c["time"], c["components"], where="post", color="C3", label="components")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("connected components", color="C3")
    ax.set_ylim(0, max(2, int(c["components"].max()) + 1))
    twin = ax.twinx()
    twin.plot(c["time"], c["degree_mean"], color="C0", label="mean degree")
    twin.fill_between(c["time"], c["degree_min"], c["degree_max"], color="C0", alpha=0.15)
    twin.set_ylabel("node degree (mean; band: min–max)", color="C0")
    twin.set_ylim(0, max(1, int(c["degree_max"].max()) + 1))
    ax.set_title(f"connectivity over time (range {range_m:g} m)")
    return save_figure(fig, out)


def plot_channel_utilisation(medium: dict, out: Path) -> list[Path]:
    """Per node: busy fraction, own airtime and collision rate of the shared channel."""
    util = medium.get("utilisation") or {}
    if not util:
        return []
    nodes = list(util)
    share = medium.get("airtime_share") or {}
    coll = medium.get("collision_rate") or {}
    x = np.arange(len(nodes))
    fig, ax = new_figure(min(3.0 + 0.45 * len(nodes), 12.0), 3.8)

    def vals(d: dict) -> np.ndarray:
        return np.array([np.nan if d.get(n) is None else float(d[n]) for n in nodes])

    ax.bar(x - 0.27, vals(util), 0.27, label="channel busy (sensed)", color="C0")
    ax.bar(x, vals(share), 0.27, label="own airtime", color="C2")
    ax.bar(x + 0.27, vals(coll), 0.27, label="collision rate (receptions)", color="C3")
    ax.set_xticks(x, nodes, rotation=60, fontsize=7)
    ax.set_ylim(0, 1.3)
    ax.set_ylabel("fraction")
    ax.set_title("shared channel per node")
    ax.legend(fontsize=7, loc="upper center", ncol=3)
    return save_figure(fig, out)
