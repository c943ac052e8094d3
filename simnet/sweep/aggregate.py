"""Aggregation over seeds: per setting, the mean of each metric and its 95 % interval.

Computed with :func:`analysis.stats.mean_ci` (the figures use the same): the interval is
the two-sided Student-t confidence interval of the mean over the seeds of a setting,
``mean ± t(0.975, n-1) · s / √n`` with ``s`` the sample standard deviation
(``ddof=1``); with one seed it collapses to the value. For metrics in [0, 1] (IDF1, IDP,
IDR, HOTA, recall, precision, ratios) it is computed on the logit scale and mapped back, so
it stays inside [0, 1]. NaN values (a metric a run did not produce) are left out; only runs
with status ``ok`` count.
"""

from __future__ import annotations

import pandas as pd

from analysis.stats import mean_ci, unit_bounded

NON_METRIC = ("key", "variant", "seed", "status", "error", "attempts", "run_dir")
"""Bookkeeping columns of a results table (neither settings nor metrics)."""


def metric_columns(table: pd.DataFrame, settings: list[str]) -> list[str]:
    """The numeric result columns of ``table`` (not a setting, seed or bookkeeping column)."""
    skip = set(settings) | set(NON_METRIC)
    return [c for c in table.columns if c not in skip and pd.api.types.is_float_dtype(table[c])]


def aggregate(
    table: pd.DataFrame,
    settings: list[str],
    metrics: list[str] | None = None,
    level: float = 0.95,
) -> pd.DataFrame:
    """Group ``table`` by ``settings`` and summarise ``metrics`` over the seeds.

    Parameters
    ----------
    table : pandas.DataFrame
        The results table (:func:`simnet.sweep.export.results_table`).
    settings : list of str
        Grouping columns (variant and swept keys); everything else varying is a seed.
    metrics : list of str, optional
        Columns to summarise; default every metric column.
    level : float
        Confidence level.

    Returns
    -------
    pandas.DataFrame
        ``settings``, ``n`` (seeds with status ok), then ``<metric>_mean``,
        ``<metric>_lo``, ``<metric>_hi`` for each metric; one row per setting, sorted.
    """
    ok = table[table["status"] == "ok"] if "status" in table.columns else table
    metrics = metric_columns(table, settings) if metrics is None else metrics
    columns = [*settings, "n"] + [f"{m}_{s}" for m in metrics for s in ("mean", "lo", "hi")]
    if len(ok) == 0:
        return pd.DataFrame(columns=columns)
    records = []
    groups = ok.groupby(settings, sort=True, dropna=False) if settings else [((), ok)]
    for key, part in groups:
        key = key if isinstance(key, tuple) else (key,)
        values: list[float] = []
        for m in metrics:
            values += mean_ci(part[m].to_numpy(), level, unit_bounded(m))
        records.append((*key, len(part), *values))
    return pd.DataFrame.from_records(records, columns=columns)
