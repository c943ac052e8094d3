"""The results table of a sweep, from its store, and its export to Parquet and CSV.

:func:`results_table` gives one row per finished run, sorted by key, with columns:

``key``; ``variant`` (only if the sweep has variants); one column per swept key, named
as written in the sweep file (``network.link.loss.p``); ``seed``; ``status`` (``ok`` or
``failed``); ``error`` (``""`` when ok); ``attempts``; ``run_dir`` (relative to the sweep
folder); then every metric column of :mod:`simnet.sweep.summary`, sorted by name.

The table holds only what the runs determine, so the same sweep gives byte-identical
files whatever executor ran it; wall times and workers are in ``timings.csv``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from simnet.sweep.aggregate import NON_METRIC, aggregate
from simnet.sweep.expand import yaml_value
from simnet.sweep.store import STORE_NAME, ResultStore

FIXED_COLUMNS = NON_METRIC
TIMING_COLUMNS = ("key", "wall_time_s", "worker", "session", "finished_at")


def _param_column(values: list[Any]) -> list[Any]:
    """Numbers, strings and booleans stay as they are; anything else becomes YAML text."""
    present = [v for v in values if v is not None]
    kinds = set()
    for v in present:
        if isinstance(v, bool):
            kinds.add("bool")
        elif isinstance(v, int | float):
            kinds.add("number")
        elif isinstance(v, str):
            kinds.add("str")
        else:
            kinds.add("other")
    if len(kinds) <= 1 and "other" not in kinds:
        if kinds == {"number"}:
            return [np.nan if v is None else v for v in values]
        return values
    return [None if v is None else (v if isinstance(v, str) else yaml_value(v)) for v in values]


def results_table(store: ResultStore) -> pd.DataFrame:
    """Every finished run of ``store`` (see the module docstring)."""
    meta = store.meta()
    rows = list(store.rows())
    axes = list(meta.get("axes", []))
    for row in rows:
        axes += [k for k in row["params"] if k not in axes]
    metric_names = sorted({m for row in rows for m in row["metrics"]})
    data: dict[str, Any] = {"key": [r["key"] for r in rows]}
    if meta.get("variants") or any(r["variant"] is not None for r in rows):
        data["variant"] = [r["variant"] for r in rows]
    for axis in axes:
        data[axis] = _param_column([r["params"].get(axis) for r in rows])
    for name in FIXED_COLUMNS[2:]:
        data[name] = [r[name] for r in rows]
    for name in ("seed", "attempts"):
        data[name] = np.array(data[name], dtype=np.int64)
    for name in metric_names:
        data[name] = np.array([r["metrics"].get(name, np.nan) for r in rows], dtype=np.float64)
    return pd.DataFrame(data)


def timings_table(store: ResultStore) -> pd.DataFrame:
    """Wall time, worker, session and finish time of every run, sorted by key."""
    rows = [{c: r[c] for c in TIMING_COLUMNS} for r in store.rows()]
    return pd.DataFrame(rows, columns=list(TIMING_COLUMNS))


def swept_columns(table: pd.DataFrame, store_meta: dict[str, Any]) -> list[str]:
    """The columns that identify a setting: ``variant`` (if any) and the swept keys."""
    out = ["variant"] if "variant" in table.columns else []
    metric_like = set(FIXED_COLUMNS)
    out += [c for c in store_meta.get("axes", []) if c in table.columns and c not in metric_like]
    return out


def load_results(sweep_dir: str | Path) -> tuple[pd.DataFrame, list[str]]:
    """The results table of a sweep folder and its setting columns.

    Raises
    ------
    InputError
        If the folder has no results store.
    """
    with ResultStore(Path(sweep_dir) / STORE_NAME, readonly=True) as store:
        table = results_table(store)
        return table, swept_columns(table, store.meta())


def write_parquet(table: pd.DataFrame, path: Path) -> None:
    """Parquet without the index (byte-identical for identical tables)."""
    pq.write_table(pa.Table.from_pandas(table, preserve_index=False), path, compression="zstd")


def export_results(sweep_dir: str | Path) -> list[Path]:
    """Write ``results.parquet``, ``results.csv``, ``summary.csv`` and ``timings.csv``.

    ``summary.csv`` is :func:`simnet.sweep.aggregate.aggregate` of the ok runs: per
    setting, the number of seeds and every metric's mean and 95 % interval.

    Returns
    -------
    list of Path
        The files written, in the sweep folder.
    """
    sweep_dir = Path(sweep_dir)
    with ResultStore(sweep_dir / STORE_NAME, readonly=True) as store:
        table = results_table(store)
        settings = swept_columns(table, store.meta())
        timings = timings_table(store)
    paths = [
        sweep_dir / n for n in ("results.parquet", "results.csv", "summary.csv", "timings.csv")
    ]
    write_parquet(table, paths[0])
    table.to_csv(paths[1], index=False)
    aggregate(table, settings).to_csv(paths[2], index=False)
    timings.to_csv(paths[3], index=False)
    return paths
