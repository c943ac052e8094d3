"""The ``metrics.json`` of a run, computed with the analysis library's functions."""

from __future__ import annotations

import math
from typing import Any

from simnet.engine import RunResult


def clean_json(obj: Any) -> Any:
    """Recursively replace non-finite floats with None so the JSON stays valid."""
    if isinstance(obj, dict):
        return {str(k): clean_json(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [clean_json(v) for v in obj]
    if hasattr(obj, "item") and not isinstance(obj, str | bytes):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def run_metrics(result: RunResult) -> dict[str, Any]:
    """Per-camera and multi-camera tracking metrics plus communication figures."""
    from analysis.communication import communication_metrics
    from analysis.run_metrics import metrics_from_tables

    sc = result.scenario
    tables = result.tables
    metrics: dict[str, Any] = dict(metrics_from_tables(tables["truth"], tables["tracks"]))
    nodes = [s.id for s in sc.sensors]
    network = dict(communication_metrics(tables["messages"], nodes, sc.duration))
    network.update({f"model_{k}": v for k, v in result.network_summary.items()})
    metrics["network"] = network
    return clean_json(metrics)
