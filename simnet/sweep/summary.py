"""One run's ``metrics.json`` flattened to scalar columns of the sweep results table.

These are the column names ``simnet plot --x/--y`` and the exported table use:

``multicam_idf1``, ``multicam_idp``, ``multicam_idr``
    Multi-camera identity F1, precision and recall over (camera, frame) keys with global
    ids (``metrics.json`` ``multicam.IDF1`` …), 0..1. Every other scalar of ``multicam``
    appears as ``multicam_<name>`` (lower case).
``mean_mota``, ``mean_motp``, ``mean_idf1``, ``mean_idp``, ``mean_idr``, ``mean_<name>``
    Mean over cameras of each per-camera metric (``metrics.json`` ``cameras.<id>.<NAME>``),
    every camera weighted equally.
``sum_fp``, ``sum_fn``, ``sum_idsw``, ``sum_<name>``
    Sum over cameras of each per-camera count (metrics whose values are integers).
``bytes_per_node_s``
    Bytes on air per node per simulated second, mean over nodes, each transmission
    counted once (a broadcast heard by k neighbours is one): ``metrics.json``
    ``network.bytes_on_air_per_node_per_s_mean`` (or ``network.bytes_per_node_s``);
    when a run has no network metrics, counted from its ``messages`` table.
``<section>_<name>``, ``<section>_<name>_<sub>``
    Every scalar of every other section of ``metrics.json`` (``network``, ``fusion``,
    ``multicam_online``, …), and of its mappings one level down: e.g.
    ``network_delivery_ratio``, ``network_latency_s_p95``, ``network_aoi_s_mean``,
    ``network_bytes_on_air_total``, ``fusion_agreement_time_mean``,
    ``multicam_online_idf1``. Deeper mappings (per-link figures) are left out.

Names are lower case with any character other than a letter, digit or ``_`` replaced by
``_``. A metric a run did not produce is NaN (``multicam_idf1``, ``mean_mota``,
``mean_idf1`` and ``bytes_per_node_s`` are always present). Floats are kept exactly as
computed (no rounding), so equal runs give equal tables.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

BANDWIDTH_KEYS = ("network_bytes_on_air_per_node_per_s_mean", "network_bytes_per_node_s")
ALWAYS = ("multicam_idf1", "multicam_idp", "multicam_idr", "mean_mota", "mean_idf1")
_BAD = re.compile(r"[^0-9a-z_]+")


def column_name(*parts: str) -> str:
    """``("network", "latency p95")`` → ``network_latency_p95``."""
    return "_".join(_BAD.sub("_", str(p).lower()).strip("_") for p in parts if str(p))


def _scalar(value: Any) -> float | int | None:
    """A number, or None for anything that is not one (bools, strings, containers)."""
    if isinstance(value, bool) or value is None:
        return None
    if isinstance(value, int | float | np.integer | np.floating):
        return value.item() if isinstance(value, np.generic) else value
    return None


def _section(prefix: str, section: Any, depth: int) -> dict[str, float]:
    out: dict[str, float] = {}
    if not isinstance(section, Mapping):
        return out
    for name, value in section.items():
        if isinstance(value, Mapping):
            if depth > 0:
                out.update(_section(column_name(prefix, name), value, depth - 1))
            continue
        v = _scalar(value)
        if v is not None or value is None:
            out[column_name(prefix, name)] = float("nan") if v is None else float(v)
    return out


def _cameras(cameras: Any) -> dict[str, float]:
    """Means (and sums of integer counts) over cameras of each per-camera metric."""
    if not isinstance(cameras, Mapping):
        return {}
    values: dict[str, list[float]] = {}
    integral: dict[str, bool] = {}
    for cam in sorted(cameras):
        metrics = cameras[cam]
        if not isinstance(metrics, Mapping):
            continue
        for name, value in metrics.items():
            v = _scalar(value)
            if v is None and value is not None:
                continue
            values.setdefault(name, []).append(float("nan") if v is None else float(v))
            integral[name] = integral.get(name, True) and isinstance(v, int)
    out = {}
    for name, vs in values.items():
        out[column_name("mean", name)] = math.fsum(vs) / len(vs)
        if integral[name]:
            out[column_name("sum", name)] = math.fsum(vs)
    return out


def bytes_on_air_per_node_s(messages: pd.DataFrame, nodes: list[str], duration: float) -> float:
    """Bytes per node per second, counting each transmission once.

    Uses :func:`analysis.communication.communication_metrics` when available (its
    definition of a transmission), else counts distinct transmissions here.

    Parameters
    ----------
    messages : pandas.DataFrame
        The run's ``messages`` table; rows of one transmission share ``tx`` when the
        column exists, else the same (``id``, ``src``, ``hops``, ``sent_at``).
    nodes : list of str
        The node ids.
    duration : float
        Simulated duration, s.

    Returns
    -------
    float
        bytes / (node · s); NaN if there are no nodes or ``duration`` is not positive.
    """
    n_nodes = len(nodes)
    if n_nodes == 0 or duration <= 0:
        return float("nan")
    try:
        from analysis.communication import communication_metrics
    except ImportError:
        pass
    else:
        net = communication_metrics(messages, nodes, duration)
        total = net.get("bytes_on_air_total")
        return float("nan") if total is None else float(total) / (n_nodes * duration)
    if len(messages) == 0:
        return 0.0
    if "tx" in messages.columns:
        sent = messages[messages["tx"].to_numpy() >= 0].drop_duplicates("tx")
    else:
        sent = messages.drop_duplicates(["id", "src", "hops", "sent_at"])
    return float(sent["bytes"].to_numpy(np.int64).sum()) / (n_nodes * duration)


def flatten_metrics(metrics: Mapping[str, Any]) -> dict[str, float]:
    """``metrics.json`` as ``{column: float}``, sorted by name (see the module docstring).

    ``bytes_per_node_s`` is taken from ``metrics["network"]`` only; the run task fills
    it from the messages table when that is NaN.
    """
    out: dict[str, float] = dict.fromkeys(ALWAYS, float("nan"))
    out["bytes_per_node_s"] = float("nan")
    for name, section in metrics.items():
        if name == "cameras":
            out.update(_cameras(section))
        else:
            out.update(_section(name, section, 1))
    for alias in BANDWIDTH_KEYS:
        if alias in out:
            out["bytes_per_node_s"] = out[alias]
            break
    return dict(sorted(out.items()))
