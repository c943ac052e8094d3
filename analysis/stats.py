"""Summaries over seeds: mean and 95 % confidence interval of the mean (Student t).

Metrics that live in [0, 1] (IDF1, IDP, IDR, HOTA, recall, precision, MOTP, delivery
ratios; :func:`unit_bounded`) get a *transformed* interval: the t-interval is computed on
the logit of the values (clipped to ``[EPS, 1 - EPS]``) and mapped back, so it never leaves
[0, 1] and is asymmetric near the ends, where a symmetric interval of a few seeds would
cross 0 or 1. It is widened where needed to contain the arithmetic mean it is reported with.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy import special, stats

EPS = 1e-3
"""Clip of unit-bounded values before the logit (keeps a seed at exactly 0 or 1 finite)."""

_UNIT_WORDS = ("idf1", "idp", "idr", "hota", "deta", "assa", "recall", "precision", "motp",
               "ratio", "consistent")  # fmt: skip
"""Words of metrics in [0, 1]; ``fusion_consistent_pairs`` is a share, while
``fusion_agreement_never`` and ``fusion_agreement_pairs`` are counts of pairs."""

SUMMARY_COLUMNS = ("mean", "lo", "hi", "n")
"""Columns :func:`seed_summary` adds next to the group keys."""


def unit_bounded(name: str) -> bool:
    """Whether the metric called ``name`` lies in [0, 1] (by the words in its name)."""
    low = name.lower()
    if any(w in low for w in ("bytes", "time", "latency", "age", "_s_")) or low.endswith("_s"):
        return False  # sizes and durations (fusion_agreement_time_mean is in seconds)
    return any(w in low for w in _UNIT_WORDS)


def mean_ci(
    values: np.ndarray, level: float = 0.95, unit: bool = False
) -> tuple[float, float, float]:
    """Mean and the two-sided ``level`` t-interval of the mean.

    Parameters
    ----------
    values : ndarray, shape (n,)
        One value per seed (NaN values are ignored).
    level : float
        Confidence level.
    unit : bool
        The values lie in [0, 1]: the interval is the logit-transformed one (module doc).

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
    t = float(stats.t.ppf(0.5 + level / 2, len(v) - 1))
    if not unit:
        half = t * float(v.std(ddof=1)) / np.sqrt(len(v))
        return mean, mean - half, mean + half
    z = special.logit(np.clip(v, EPS, 1.0 - EPS))
    half = t * float(z.std(ddof=1)) / np.sqrt(len(z))
    lo, hi = special.expit(z.mean() - half), special.expit(z.mean() + half)
    return mean, min(float(lo), mean), max(float(hi), mean)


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
        Columns ``by + ["mean", "lo", "hi", "n"]``, sorted by ``by``; the interval of a
        metric in [0, 1] (:func:`unit_bounded`) is the transformed one.
    """
    unit = unit_bounded(value)
    missing = [c for c in [*by, value] if c not in df.columns]
    if missing:
        raise KeyError(f"missing column(s): {', '.join(missing)}")
    records = []
    for key, part in df.groupby(by, sort=True, dropna=False):
        key = key if isinstance(key, tuple) else (key,)
        mean, lo, hi = mean_ci(part[value].to_numpy(), level, unit)
        records.append((*key, mean, lo, hi, int(part[value].notna().sum())))
    return pd.DataFrame.from_records(records, columns=[*by, *SUMMARY_COLUMNS])
