"""The ``metrics.json`` of a run, computed with the analysis library's functions.

Sections:

- ``cameras``: per camera, CLEAR MOT / identity / HOTA on local track ids;
- ``multicam``: identity over (camera, frame) keys with each node's *final* labels
  (``final_global_id``: what the network agreed on by the end, the offline convention of
  the DukeMTMC evaluation), plus ``multicam_online`` with the labels as held frame by frame;
- ``fusion``: identity-agreement time and consistent cross-camera pairs
  (:mod:`analysis.agreement`);
- ``ground``: only for runs with moving platforms or ground-frame trackers: CLEAR MOT,
  identity and position RMSE on the ground plane with a 1 m distance threshold, per camera
  and multi-camera (:mod:`analysis.ground_metrics`), and the detections each node dropped
  because their ground position could not be measured;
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
    from analysis.multicam import multicam_identity
    from analysis.run_metrics import metrics_from_tables, rows_by_camera

    sc = result.scenario
    truth, tracks = result.tables["truth"], result.tables["tracks"]
    metrics: dict[str, Any] = dict(metrics_from_tables(truth, tracks))
    gt = rows_by_camera(truth, "person_id")
    metrics["multicam_online"] = metrics["multicam"]
    metrics["multicam"] = multicam_identity(gt, rows_by_camera(tracks, "final_global_id"))
    metrics["fusion"] = agreement_metrics(truth, tracks)
    if "ground" in result.tables:
        from analysis.ground_metrics import ground_metrics

        metrics["ground"] = ground_metrics(truth, result.tables["ground"], tracks)
        metrics["ground"]["dropped"] = result.ground_dropped
    metrics["network"] = dict(result.network_summary)
    metrics["policy"] = sc.fusion.policy
    return clean_json(metrics)
