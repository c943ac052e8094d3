"""Accuracy against bandwidth: Pareto frontiers and the bytes needed to reach a target IDF1.

A sweep gives one point per run: the bytes each node sent per simulated second and an
identity score (IDF1, 0..1). For one policy the points of its settings (bins, precision,
period …) form a cloud; what a policy *can* achieve is its **Pareto frontier**, the
upper-left envelope of the cloud: a point is kept when no other point has at most its
bytes and at least its IDF1 with one of the two strictly better (:func:`pareto_frontier`).

**Bytes to reach a target** (:func:`bytes_to_fraction`) is the smallest bytes at which the
frontier reaches an IDF1 target (e.g. 95 % of the centralized bound). Between two
consecutive frontier points the frontier is taken as a straight line in
(log10 bytes, IDF1): operating points of a bandwidth sweep span decades (a few hundred
bytes/s for a coarse gallery to tens of kB/s for every detection's feature), and linear
interpolation across a decade would put nearly all of a segment's IDF1 gain at its
expensive end. A segment whose cheaper end sends 0 bytes (no sharing) has no logarithm
and is interpolated on linear bytes. ``scale="linear"`` interpolates every segment on
linear bytes. A target at or below the cheapest frontier point is reached at that point's
bytes (the frontier says nothing below its cheapest point); a target above the frontier's
best IDF1 is **not reached** (NaN).

**Over seeds** (:func:`bytes_to_fraction_by_seed`, :func:`summarise_reach`) the figure is
computed per seed, each seed's frontier against that seed's own reference (the best IDF1
of the reference policy's runs of that seed), and summarised with the count of seeds that
reached it, the mean and t-interval over the seeds that did (on log10 bytes, i.e. a
geometric mean with an interval that stays positive, when all are positive;
:func:`analysis.stats.mean_ci`), their range, and a median over *all* seeds counting "not
reached" as infinitely many bytes (so the median is finite only when at least half the
seeds reached the target).

No SimPy here: this works on tables of finished runs.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
import pandas as pd

from analysis.stats import mean_ci, seed_summary

Scale = Literal["log", "linear"]

REACH_COLUMNS = ("n_seeds", "n_reached", "mean", "lo", "hi", "median", "min", "max", "reached")
"""Columns :func:`summarise_reach` adds next to the group keys."""


def pareto_frontier(bytes_: np.ndarray, score: np.ndarray) -> np.ndarray:
    """Indices of the points on the upper-left Pareto frontier, by increasing bytes.

    Parameters
    ----------
    bytes_ : ndarray, shape (n,)
        Bytes per node per second of each point (>= 0).
    score : ndarray, shape (n,)
        IDF1 (or any larger-is-better score) of each point.

    Returns
    -------
    ndarray of int, shape (k,)
        Indices into the inputs of the non-dominated points, ordered by increasing bytes
        (and so strictly increasing score). Points with a NaN coordinate are ignored; of
        several identical points the first in input order is kept.
    """
    b = np.asarray(bytes_, dtype=np.float64)
    s = np.asarray(score, dtype=np.float64)
    if b.shape != s.shape or b.ndim != 1:
        raise ValueError(f"bytes and score must be 1-d of equal length (got {b.shape}, {s.shape})")
    ok = np.flatnonzero(np.isfinite(b) & np.isfinite(s))
    order = ok[np.lexsort((ok, -s[ok], b[ok]))]  # bytes up, then score down, then input order
    keep: list[int] = []
    best = -np.inf
    for i in order:
        if s[i] > best:
            keep.append(int(i))
            best = s[i]
    return np.array(keep, dtype=np.int64)


def bytes_to_fraction(
    bytes_: np.ndarray, score: np.ndarray, target: float, scale: Scale = "log"
) -> float:
    """Smallest bytes at which the Pareto frontier of the points reaches ``target``.

    Parameters
    ----------
    bytes_ : ndarray, shape (n,)
        Bytes per node per second of each point (>= 0).
    score : ndarray, shape (n,)
        IDF1 of each point.
    target : float
        The IDF1 to reach (e.g. ``0.95 * central_idf1``).
    scale : {"log", "linear"}
        Interpolate between frontier points on log10 bytes (default; a segment starting
        at 0 bytes falls back to linear) or on linear bytes.

    Returns
    -------
    float
        Bytes per node per second; NaN when the frontier never reaches ``target`` (or there
        are no finite points, or ``target`` is NaN).
    """
    front = pareto_frontier(bytes_, score)
    if len(front) == 0 or not np.isfinite(target):
        return float("nan")
    b = np.asarray(bytes_, dtype=np.float64)[front]
    s = np.asarray(score, dtype=np.float64)[front]
    if target > s[-1]:
        return float("nan")
    i = int(np.searchsorted(s, target, side="left"))  # first frontier point with s >= target
    if i == 0 or s[i] == target:
        return float(b[i])
    w = (target - s[i - 1]) / (s[i] - s[i - 1])
    if scale == "log" and b[i - 1] > 0:
        return float(10 ** (np.log10(b[i - 1]) + w * (np.log10(b[i]) - np.log10(b[i - 1]))))
    return float(b[i - 1] + w * (b[i] - b[i - 1]))


def bytes_to_fraction_by_seed(
    table: pd.DataFrame,
    *,
    policy: str = "fusion.policy",
    reference: str = "central",
    score: str = "multicam_online_idf1",
    bytes_col: str = "bytes_per_node_s",
    seed: str = "seed",
    fraction: float = 0.95,
    by: list[str] | None = None,
    scale: Scale = "log",
) -> pd.DataFrame:
    """Per policy and seed: the bytes its frontier needs to reach ``fraction`` × the reference.

    Parameters
    ----------
    table : pandas.DataFrame
        One row per run with the ``policy``, ``seed``, ``score`` and ``bytes_col`` columns
        (and the ``by`` columns); every other column is a setting whose runs form the cloud.
    policy : str
        Column naming the policy of a run.
    reference : str
        The policy whose best ``score`` at a seed is that seed's 100 % (the centralized
        bound).
    score, bytes_col, seed : str
        Columns of the score, the bytes per node per second and the seed.
    fraction : float
        Fraction of the reference to reach.
    by : list of str, optional
        Further grouping columns (e.g. ``scenario``); references are taken within each group.
    scale : {"log", "linear"}
        Interpolation (:func:`bytes_to_fraction`).

    Returns
    -------
    pandas.DataFrame
        Columns ``by + [policy, seed, "target", "bytes"]``, one row per (group, policy,
        seed); ``bytes`` is NaN where not reached, ``target`` is NaN where the seed has no
        reference run.

    Raises
    ------
    KeyError
        A named column is missing.
    """
    by = list(by or [])
    missing = [c for c in [*by, policy, seed, score, bytes_col] if c not in table.columns]
    if missing:
        raise KeyError(f"missing column(s): {', '.join(missing)}")
    records = []
    for gkey, part in table.groupby([*by, seed], sort=True, dropna=False):
        gkey = gkey if isinstance(gkey, tuple) else (gkey,)
        ref = part.loc[part[policy] == reference, score].to_numpy(np.float64)
        ref = ref[np.isfinite(ref)]
        target = fraction * float(ref.max()) if len(ref) else float("nan")
        for name, runs in part.groupby(policy, sort=True):
            needed = bytes_to_fraction(
                runs[bytes_col].to_numpy(), runs[score].to_numpy(), target, scale
            )
            records.append((*gkey[:-1], name, gkey[-1], target, needed))
    columns = [*by, policy, seed, "target", "bytes"]
    out = pd.DataFrame.from_records(records, columns=columns)
    return out.sort_values([*by, policy, seed], kind="stable", ignore_index=True)


def _reach_ci(hit: np.ndarray, level: float, scale: Scale) -> tuple[float, float, float]:
    """Mean and interval of reached bytes: geometric (on log10) when ``scale="log"`` and every
    value is positive, else arithmetic."""
    if scale == "log" and len(hit) and (hit > 0).all():
        mean, lo, hi = mean_ci(np.log10(hit), level)
        return float(10**mean), float(10**lo), float(10**hi)
    return mean_ci(hit, level)


def summarise_reach(
    per_seed: pd.DataFrame, by: list[str], level: float = 0.95, scale: Scale = "log"
) -> pd.DataFrame:
    """Summary over seeds of the per-seed bytes from :func:`bytes_to_fraction_by_seed`.

    Parameters
    ----------
    per_seed : pandas.DataFrame
        Columns ``by``, ``"target"`` and ``"bytes"`` (NaN = not reached), one row per seed.
    by : list of str
        Grouping columns (e.g. ``["fusion.policy"]``).
    level : float
        Confidence level of the interval.
    scale : {"log", "linear"}
        ``log`` (default): the mean and t-interval are taken on log10 bytes and mapped back
        (a geometric mean, an interval that stays positive and is as asymmetric as the
        decades the figures span) when every reached value is positive; with a 0 among them
        (a policy that reaches the target without sending) and with ``linear``, the
        arithmetic mean and t-interval.

    Returns
    -------
    pandas.DataFrame
        Columns ``by + REACH_COLUMNS``: seeds with a reference (``n_seeds``), seeds that
        reached the target (``n_reached``), mean and t-interval over the reached seeds
        (``scale``), median over all seeds with "not reached"
        counted as +inf, min and max over the reached seeds, and the text
        ``"reached in k/n seeds"``.
    """
    records = []
    for key, part in per_seed.groupby(by, sort=True, dropna=False):
        key = key if isinstance(key, tuple) else (key,)
        part = part[np.isfinite(part["target"].to_numpy(np.float64))]
        v = part["bytes"].to_numpy(np.float64)
        hit = v[np.isfinite(v)]
        mean, lo, hi = _reach_ci(hit, level, scale)
        median = float(np.median(np.where(np.isfinite(v), v, np.inf))) if len(v) else np.nan
        lo_v, hi_v = (float(hit.min()), float(hit.max())) if len(hit) else (np.nan, np.nan)
        text = f"reached in {len(hit)}/{len(v)} seeds"
        records.append((*key, len(v), len(hit), mean, lo, hi, median, lo_v, hi_v, text))
    return pd.DataFrame.from_records(records, columns=[*by, *REACH_COLUMNS])


def agreement_time_summary(
    table: pd.DataFrame, by: list[str], column: str = "fusion_agreement_time_mean"
) -> pd.DataFrame:
    """Time to a consistent global identity (s), mean and interval over seeds per group.

    The per-run figure is the run's mean agreement time (:mod:`analysis.agreement`,
    ``metrics.json`` ``fusion.agreement_time_mean``): from a person's first sighting by a
    later camera until that camera's online label equals the earlier camera's final one.

    Parameters
    ----------
    table : pandas.DataFrame
        One row per run with the ``by`` columns and ``column``.
    by : list of str
        Grouping columns (the settings).
    column : str
        Per-run agreement time column.

    Returns
    -------
    pandas.DataFrame
        Columns ``by + ["mean", "lo", "hi", "n"]`` (``n`` counts runs in which some pair
        agreed); the plain t-interval (seconds are not bounded to [0, 1]).
    """
    return seed_summary(table, by, column)


def reach_table(
    table: pd.DataFrame,
    scores: tuple[str, ...] = ("multicam_online_idf1", "multicam_idf1"),
    *,
    policy: str = "fusion.policy",
    reference: str = "central",
    fraction: float = 0.95,
    by: list[str] | None = None,
    scale: Scale = "log",
) -> pd.DataFrame:
    """Bytes to reach ``fraction`` of the reference, summarised over seeds, per score column.

    Parameters
    ----------
    table : pandas.DataFrame
        One row per run (see :func:`bytes_to_fraction_by_seed`).
    scores : tuple of str
        Score columns, one block of rows each (those absent from ``table`` are skipped).
    policy, reference, fraction, by, scale
        As in :func:`bytes_to_fraction_by_seed`.

    Returns
    -------
    pandas.DataFrame
        Columns ``["metric", *by, policy, *REACH_COLUMNS]``.
    """
    by = list(by or [])
    parts = []
    for score in (s for s in scores if s in table.columns):
        per = bytes_to_fraction_by_seed(table, policy=policy, reference=reference, score=score,
                                        fraction=fraction, by=by, scale=scale)  # fmt: skip
        parts.append(summarise_reach(per, [*by, policy], scale=scale).assign(metric=score))
    if not parts:
        raise KeyError(f"none of the score columns {', '.join(scores)} is in the table")
    out = pd.concat(parts, ignore_index=True)
    return out[["metric", *by, policy, *REACH_COLUMNS]]
