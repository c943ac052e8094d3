"""The ``metrics.json`` of a run, computed with the analysis library's functions.

Sections:

- ``cameras``: per camera, CLEAR MOT / identity / HOTA on local track ids;
- ``multicam``: identity over (camera, frame) keys with each node's *final* labels
  (``final_global_id``: what the network agreed on by the end, the offline convention of
  the DukeMTMC evaluation), plus ``multicam_online`` with the labels as held frame by frame;
- ``fusion``: identity-agreement time and consistent cross-camera pairs
  (:mod:`analysis.agreement`);
- ``network``: the network model's summary: communication figures
  (:mod:`analysis.communication`) and the model's own counters.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from simnet.engine import RunResult


def clean_json(obj: Any) -> Any:
    """Recursively replace non-finite floats with None so the JSON stays valid."""
    if isinstance(obj, dict):
        return {str(k): clean_json(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [clean_json(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def run_metrics(result: RunResult) -> dict[str, Any]:
    """Every section of ``metrics.json`` (see the module doc)."""
    from analysis.agreement import agreement_metrics
    from analysis.run_metrics import metrics_from_tables

    sc = result.scenario
    truth, tracks = result.tables["truth"], result.tables["tracks"]
    scored = metrics_from_tables(truth, tracks, final_ids=True)
    metrics: dict[str, Any] = {
        "cameras": scored["cameras"],
        "multicam": scored["multicam_final"],
        "multicam_online": scored["multicam"],
    }
    metrics["fusion"] = agreement_metrics(truth, tracks)
    metrics["network"] = dict(result.network_summary)
    metrics["policy"] = sc.fusion.policy
    return clean_json(metrics)
