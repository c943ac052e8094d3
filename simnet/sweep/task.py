"""The unit of work a sweep sends to a worker: run one resolved scenario, summarise it.

:func:`run_task` is a top-level function of plain arguments so any executor can ship it
(pickled by Dask to another process or machine). It never writes to the results store;
it returns a small dict the driver records.
"""

from __future__ import annotations

import math
import os
import socket
import time
import traceback
from pathlib import Path
from typing import Any

import yaml


def _describe(exc: BaseException) -> str:
    """``RuntimeError: message (at engine.py:123)`` — the error and its innermost frame."""
    text = f"{type(exc).__name__}: {exc}".strip()
    frames = traceback.extract_tb(exc.__traceback__)
    if frames:
        last = frames[-1]
        text += f" (at {Path(last.filename).name}:{last.lineno})"
    return text


def run_task(key: str, scenario_yaml: str, base_dir: str, out_dir: str) -> dict[str, Any]:
    """Run one scenario and return its summary.

    Parameters
    ----------
    key : str
        The run key (echoed back).
    scenario_yaml : str
        The fully resolved scenario, as ``Scenario.resolved_yaml()`` gives it.
    base_dir : str
        Folder the scenario's relative paths resolve against.
    out_dir : str
        The run folder to write (atomically, by :func:`simnet.runner.execute`).

    Returns
    -------
    dict
        ``key``; ``status`` ``"ok"`` or ``"failed"``; ``error`` (``""`` when ok);
        ``metrics`` the flattened summary (:mod:`simnet.sweep.summary`, empty when
        failed); ``wall_time_s``; ``worker`` (``host:pid``).
    """
    start = time.perf_counter()
    try:
        metrics = _run(scenario_yaml, Path(base_dir), Path(out_dir))
        status, error = "ok", ""
    except Exception as exc:  # any failure of a run is recorded, never raised
        metrics, status, error = {}, "failed", _describe(exc)
    return {
        "key": key,
        "status": status,
        "error": error,
        "metrics": metrics,
        "wall_time_s": time.perf_counter() - start,
        "worker": f"{socket.gethostname()}:{os.getpid()}",
    }


def _run(scenario_yaml: str, base_dir: Path, out_dir: Path) -> dict[str, float]:
    from simnet.runner import execute
    from simnet.scenario import LoadedScenario, Scenario
    from simnet.sweep.summary import bytes_on_air_per_node_s, flatten_metrics

    scenario = Scenario.model_validate(yaml.safe_load(scenario_yaml))
    loaded = LoadedScenario(scenario, out_dir / "scenario.yaml", base_dir)
    result, metrics, _ = execute(loaded, out_dir)
    flat = flatten_metrics(metrics)
    if math.isnan(flat["bytes_per_node_s"]):
        flat["bytes_per_node_s"] = bytes_on_air_per_node_s(
            result.tables["messages"], [s.id for s in scenario.sensors], scenario.duration
        )
    return flat


def warm_up() -> bool:
    """Import what a run needs (called once per worker so the first run is not slower)."""
    import simnet.runner
    import simnet.sweep.summary  # noqa: F401

    return True
