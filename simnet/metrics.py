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
import pandas as pd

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


def _rows(table: pd.DataFrame, id_column: str) -> dict[str, np.ndarray]:
    out = {}
    for cam, part in table.groupby("camera", sort=True):
        rows = np.full((len(part), 10), -1.0)
        rows[:, 0] = part["frame"].to_numpy(np.float64)
        rows[:, 1] = part[id_column].to_numpy(np.float64)
        rows[:, 2:6] = part[["left", "top", "width", "height"]].to_numpy(np.float64)
        rows[:, 6] = 1.0
        out[str(cam)] = rows
    return out


def run_metrics(result: RunResult) -> dict[str, Any]:
    """Every section of ``metrics.json`` (see the module doc)."""
    from analysis.agreement import agreement_metrics
    from analysis.multicam import multicam_identity
    from analysis.run_metrics import metrics_from_tables

    sc = result.scenario
    truth, tracks = result.tables["truth"], result.tables["tracks"]
    metrics: dict[str, Any] = dict(metrics_from_tables(truth, tracks))
    gt = _rows(truth, "person_id")
    metrics["multicam_online"] = metrics["multicam"]
    metrics["multicam"] = multicam_identity(gt, _rows(tracks, "final_global_id"))
    metrics["fusion"] = agreement_metrics(truth, tracks)
    metrics["network"] = dict(result.network_summary)
    metrics["policy"] = sc.fusion.policy
    return clean_json(metrics)
