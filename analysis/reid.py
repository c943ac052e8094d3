"""Re-identification evaluation of gallery representations (the paper's re-ID study).

Per sequence, the re-ID features of ground-truth crops are split per identity 80/20 into a
gallery part and a query part (seeded). The gallery part of each identity is summarized by a
representation (``full``: every feature; ``mean``; ``random`` L-bin; ``orientation`` L-bin by
S2T ratio, with fixed or k-means edges), which is a set of bins: means ``(L, D)`` and counts
``(L,)``. A query is compared with every non-empty bin of every identity (Euclidean distance);
its predicted identity is that of the closest bin.

- **rank-1**: fraction of queries whose closest bin belongs to their identity;
- **mAP**: mean over queries of the average precision of the ranked list of non-empty bins,
  a bin being relevant when it belongs to the query's identity (for a ``full`` gallery this is
  the usual feature-level re-ID mAP; for a ``mean`` gallery it is the reciprocal rank);
- **gallery size**: the number of non-empty bins, i.e. stored features.

Representations are built outside this module (``trackers.gallery`` holds the binning rules;
``analysis`` does not import it): :func:`reid_study` takes one *builder* per representation,
a callable ``(features (n, D), s2t (n,), ids (n,)) -> (labels (N,), bins (N, L, D),
counts (N, L))``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

Builder = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]
"""``(features, s2t, ids) -> (labels, bins, counts)`` for the gallery part of a split."""

REID_COLUMNS = ("representation", "rank1", "mAP", "gallery_size", "n_queries")
"""Columns of :func:`reid_study`'s table."""


@dataclass(frozen=True)
class ReidScore:
    """Result of scoring one gallery representation.

    Attributes
    ----------
    rank1 : float
        Fraction of queries whose nearest bin has their identity.
    mean_ap : float
        Mean average precision over queries (bin level).
    gallery_size : int
        Number of non-empty bins (stored features).
    n_queries : int
        Queries scored (those whose identity has at least one non-empty bin).
    """

    rank1: float
    mean_ap: float
    gallery_size: int
    n_queries: int


def split_gallery_query(
    ids: np.ndarray, rng: np.random.Generator, gallery_fraction: float = 0.8
) -> np.ndarray:
    """Per-identity random split of samples into gallery and query.

    Parameters
    ----------
    ids : ndarray, shape (n,), int
        Identity of each sample.
    rng : numpy.random.Generator
    gallery_fraction : float
        Share of each identity's samples put in the gallery, rounded, at least one sample.

    Returns
    -------
    ndarray, shape (n,), bool
        True for gallery samples, False for queries.
    """
    ids = np.asarray(ids).reshape(-1)
    order = rng.permutation(len(ids))
    shuffled = ids[order]
    by_id = np.argsort(shuffled, kind="stable")
    sorted_ids = shuffled[by_id]
    starts = np.flatnonzero(np.r_[True, sorted_ids[1:] != sorted_ids[:-1]])
    sizes = np.diff(np.r_[starts, len(ids)])
    rank = np.arange(len(ids)) - np.repeat(starts, sizes)
    n_gallery = np.maximum(1, np.rint(gallery_fraction * sizes)).astype(np.int64)
    in_gallery = rank < np.repeat(n_gallery, sizes)
    mask = np.zeros(len(ids), dtype=bool)
    mask[order[by_id]] = in_gallery
    return mask


def _flatten(
    labels: np.ndarray, bins: np.ndarray, counts: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Non-empty bins as ``(features (B, D), labels (B,))``."""
    bins = np.asarray(bins, dtype=np.float64)
    counts = np.asarray(counts)
    if bins.ndim != 3 or counts.shape != bins.shape[:2] or len(labels) != len(bins):
        raise ValueError(
            f"expected labels (N,), bins (N, L, D), counts (N, L); got {np.shape(labels)}, "
            f"{bins.shape}, {counts.shape}"
        )
    full = counts > 0
    return bins[full], np.repeat(np.asarray(labels), full.sum(axis=1))


def _average_precision(relevant: np.ndarray) -> np.ndarray:
    """AP of each row of a ranked relevance matrix ``(q, B)`` (rows with >= 1 relevant)."""
    hits = np.cumsum(relevant, axis=1)
    ranks = np.arange(1, relevant.shape[1] + 1)
    precision_at_hits = np.where(relevant, hits / ranks, 0.0)
    return precision_at_hits.sum(axis=1) / relevant.sum(axis=1)


def score_representation(
    labels: np.ndarray,
    bins: np.ndarray,
    counts: np.ndarray,
    queries: np.ndarray,
    query_labels: np.ndarray,
    chunk: int = 512,
) -> ReidScore:
    """Rank-1 and mAP of queries against per-identity binned galleries.

    Parameters
    ----------
    labels : ndarray, shape (N,)
        Identity of each gallery.
    bins : ndarray, shape (N, L, D)
        Mean feature of each bin (ignored where the count is 0).
    counts : ndarray, shape (N, L)
        Features averaged into each bin.
    queries : ndarray, shape (q, D)
        Query features.
    query_labels : ndarray, shape (q,)
        Identity of each query.
    chunk : int
        Queries per distance block (bounds memory at ``chunk * B`` floats).

    Returns
    -------
    ReidScore
        Queries whose identity has no non-empty bin are left out (``n_queries`` counts the
        rest); with no query left, rank-1 and mAP are NaN.
    """
    feats, bin_labels = _flatten(labels, bins, counts)
    queries = np.asarray(queries, dtype=np.float64).reshape(len(query_labels), -1)
    query_labels = np.asarray(query_labels)
    keep = np.isin(query_labels, bin_labels)
    queries, query_labels = queries[keep], query_labels[keep]
    if len(queries) == 0:
        return ReidScore(float("nan"), float("nan"), len(feats), 0)
    sq = (feats * feats).sum(axis=1)
    top1 = ap_sum = 0.0
    for start in range(0, len(queries), chunk):
        q = queries[start : start + chunk]
        d2 = (q * q).sum(axis=1)[:, None] + sq[None, :] - 2.0 * q @ feats.T
        order = np.argsort(d2, axis=1, kind="stable")
        relevant = bin_labels[order] == query_labels[start : start + chunk, None]
        top1 += float(relevant[:, 0].sum())
        ap_sum += float(_average_precision(relevant).sum())
    n = len(queries)
    return ReidScore(top1 / n, ap_sum / n, len(feats), n)


def reid_study(
    features: np.ndarray,
    s2t: np.ndarray,
    ids: np.ndarray,
    builders: Mapping[str, Builder],
    rng: np.random.Generator,
    gallery_fraction: float = 0.8,
) -> pd.DataFrame:
    """Score several gallery representations on one seeded gallery/query split.

    Parameters
    ----------
    features : ndarray, shape (n, D)
        Re-ID features of ground-truth crops.
    s2t : ndarray, shape (n,)
        S2T orientation ratio of each crop (NaN where undefined).
    ids : ndarray, shape (n,)
        Person identity of each crop.
    builders : mapping of str to Builder
        Representation name -> builder applied to the gallery part.
    rng : numpy.random.Generator
        Draws the split (the same split for every representation).
    gallery_fraction : float
        Gallery share per identity.

    Returns
    -------
    pandas.DataFrame
        One row per representation, columns :data:`REID_COLUMNS`.
    """
    features = np.asarray(features, dtype=np.float64)
    s2t = np.asarray(s2t, dtype=np.float64).reshape(-1)
    ids = np.asarray(ids).reshape(-1)
    if not (len(features) == len(s2t) == len(ids)):
        raise ValueError(
            f"features, s2t and ids differ in length: {len(features)}, {len(s2t)}, {len(ids)}"
        )
    gallery = split_gallery_query(ids, rng, gallery_fraction)
    query = ~gallery
    records = []
    for name, build in builders.items():
        labels, bins, counts = build(features[gallery], s2t[gallery], ids[gallery])
        score = score_representation(labels, bins, counts, features[query], ids[query])
        records.append((name, score.rank1, score.mean_ap, score.gallery_size, score.n_queries))
    return pd.DataFrame.from_records(records, columns=list(REID_COLUMNS))
