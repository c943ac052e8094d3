"""Summaries over seeds: mean and 95 % confidence interval of the mean (Student t)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import stats

SUMMARY_COLUMNS = ("mean", "lo", "hi", "n")
"""Columns :func:`seed_summary` adds next to the group keys."""


def mean_ci(values: np.ndarray, level: float = 0.95) -> tuple[float, float, float]:
    """Mean and the two-sided ``level`` t-interval of the mean.

    Parameters
    ----------
    values : ndarray, shape (n,)
        One value per seed (NaN values are ignored).
    level : float
        Confidence level.

    Returns
    -------
    tuple of float
        ``(mean, lo, hi)``; with one value the interval is the point itself, with none all NaN.
    """
    v = np.asarray(values, dtype=np.float64)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return float("nan"), float("nan"), float("nan")
    mean = float(v.mean())
    if len(v) == 1:
        return mean, mean, mean
    half = float(stats.t.ppf(0.5 + level / 2, len(v) - 1) * v.std(ddof=1) / np.sqrt(len(v)))
    return mean, mean - half, mean + half


def seed_summary(df: pd.DataFrame, by: list[str], value: str, level: float = 0.95) -> pd.DataFrame:
    """Mean and confidence interval of ``value`` per group of ``by`` (rows = seeds).

    Parameters
    ----------
    df : pandas.DataFrame
        One row per run, with the ``by`` columns and ``value``.
    by : list of str
        Grouping columns (the settings; every other variation is treated as seeds).
    value : str
        Column to summarize.
    level : float
        Confidence level.

    Returns
    -------
    pandas.DataFrame
        Columns ``by + ["mean", "lo", "hi", "n"]``, sorted by ``by``.
    """
    missing = [c for c in [*by, value] if c not in df.columns]
    if missing:
        raise KeyError(f"missing column(s): {', '.join(missing)}")
    records = []
    for key, part in df.groupby(by, sort=True, dropna=False):
        key = key if isinstance(key, tuple) else (key,)
        mean, lo, hi = mean_ci(part[value].to_numpy(), level)
        records.append((*key, mean, lo, hi, int(part[value].notna().sum())))
    return pd.DataFrame.from_records(records, columns=[*by, *SUMMARY_COLUMNS])
