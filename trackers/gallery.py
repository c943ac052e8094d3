"""Appearance galleries: how a track's re-ID features are summarized, and their distances.

Kinds:

``full``
    every feature, kept in a ring buffer of ``budget`` slots per track (O(F·D)).
``mean``
    one running mean (O(D)).
``random``
    ``L`` running means; each feature goes to a uniformly random bin (the paper's control
    showing that orientation, not the number of bins, helps).
``orientation``
    ``L`` running means, one per S2T bin ``[b_{l-1}, b_l)`` with edges shared by every sensor
    (a configurable list, ``L`` uniform bins over a range, or edges from k-means over S2T
    values, :func:`kmeans_edges`). Features whose S2T ratio is undefined go into no bin.

Every gallery also keeps the running mean of all its features (``mean``, ``n_mean``), used
when no bin applies. Storage is batched: ``bins (..., L, D) float32``, ``counts (..., L)``,
``mean (..., D) float32``, ``n_mean (...,)``, so a tracker holds the galleries of all its
tracks (and particles) in a few arrays; :class:`Gallery` wraps one track's.

Distances (features are unit-norm by convention; distances are Euclidean):

- within a sensor, detection ↔ track: the minimum over the track's non-empty bins of
  ``‖f - η_l‖`` (the paper's "closest bin"); a track with no non-empty bin uses its overall
  mean; a track with no feature at all is at infinite distance.
- across sensors, gallery ↔ gallery (:func:`cross_distance`): for ``mean`` and
  ``orientation``, the paper's L2 over corresponding bins, ``‖η^a - η^b‖`` over the
  stacked ``L·D`` vector. **Rule for bins one side lacks:** only bins non-empty on both sides
  (the set ``S``) are compared and the sum is rescaled to all ``L`` bins,
  ``d = sqrt(L / |S| · Σ_{l∈S} ‖η^a_l - η^b_l‖²)``; if ``S`` is empty the two galleries'
  count-weighted mean features are compared on the same scale, ``d = sqrt(L)·‖η̄^a - η̄^b‖``.
  For ``full`` and ``random`` galleries, whose slots do not correspond, the distance is the
  minimum over all pairs of non-empty slots.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.cluster.vq import kmeans2

from trackers.orientation import orientation_bin, uniform_edges

GALLERY_KINDS: tuple[str, ...] = ("full", "mean", "random", "orientation")


@dataclass(frozen=True)
class GallerySpec:
    """How features are binned; shared by every track (and sensor) that must agree.

    Parameters
    ----------
    kind : str
        One of :data:`GALLERY_KINDS`.
    n_bins : int
        ``L`` for ``random`` and ``orientation`` (ignored when ``edges`` is given).
    edges : tuple of float, optional
        Shared S2T bin edges ``b_0 < … < b_L`` for ``orientation``; default ``n_bins``
        uniform bins over ``s2t_range``.
    s2t_range : tuple of float
        ``(low, high)`` of the uniform default edges.
    budget : int
        Slots per track of a ``full`` gallery (oldest feature overwritten first).
    """

    kind: str = "orientation"
    n_bins: int = 6
    edges: tuple[float, ...] | None = None
    s2t_range: tuple[float, float] = (-1.0, 1.0)
    budget: int = 100

    def __post_init__(self) -> None:
        if self.kind not in GALLERY_KINDS:
            raise ValueError(f"gallery kind must be one of {GALLERY_KINDS}, got {self.kind!r}")
        if self.n_bins < 1 or self.budget < 1:
            raise ValueError(f"n_bins and budget must be >= 1, got {self.n_bins}, {self.budget}")
        if self.edges is not None:
            e = np.asarray(self.edges, dtype=np.float64)
            if e.ndim != 1 or len(e) < 2 or np.any(np.diff(e) <= 0):
                raise ValueError(f"edges must be strictly increasing, >= 2 values: {self.edges}")
            object.__setattr__(self, "edges", tuple(float(v) for v in e))

    @property
    def slots(self) -> int:
        """Number of slots ``L`` per track."""
        if self.kind == "mean":
            return 1
        if self.kind == "full":
            return self.budget
        if self.kind == "orientation" and self.edges is not None:
            return len(self.edges) - 1
        return self.n_bins

    def bin_edges(self) -> np.ndarray:
        """The S2T edges ``(L + 1,)`` of an ``orientation`` gallery."""
        if self.edges is not None:
            return np.asarray(self.edges)
        return uniform_edges(self.n_bins, *self.s2t_range)

    def assign(self, s2t: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Bin of each feature for ``mean`` / ``random`` / ``orientation``.

        Parameters
        ----------
        s2t : ndarray, shape (n,)
            S2T ratios (NaN where undefined); only ``orientation`` reads them.
        rng : numpy.random.Generator
            Draws the bins of a ``random`` gallery.

        Returns
        -------
        ndarray, shape (n,), int64
            Slot index, -1 for "no bin" (undefined S2T). For ``full`` all zeros: the
            ring-buffer slot is chosen by :func:`gallery_add`.
        """
        s2t = np.asarray(s2t, dtype=np.float64).reshape(-1)
        if self.kind == "orientation":
            # orientation_bin with the validated interior edges, cached on first use
            inner = self.__dict__.get("_inner_edges")
            if inner is None:
                edges = self.bin_edges()
                orientation_bin(np.zeros(0), edges)  # validates
                inner = edges[1:-1].copy()
                object.__setattr__(self, "_inner_edges", inner)
            return np.where(np.isnan(s2t), -1, inner.searchsorted(s2t, side="right"))
        if self.kind == "random":
            return rng.integers(0, self.n_bins, len(s2t)).astype(np.int64)
        return np.zeros(len(s2t), np.int64)


def kmeans_edges(values: np.ndarray, n_bins: int, rng: np.random.Generator) -> np.ndarray:
    """Shared S2T edges from k-means over S2T values (the paper's re-ID study).

    The 1-d k-means partition is exactly the set of intervals split at the midpoints between
    sorted centroids, so it is expressed as edges usable by every sensor.

    Parameters
    ----------
    values : ndarray, shape (n,)
        S2T ratios (NaN entries are ignored).
    n_bins : int
        Number of clusters ``L``.
    rng : numpy.random.Generator
        Seeds the k-means++ initialization.

    Returns
    -------
    ndarray, shape (L + 1,)
        ``[min, midpoints…, max]``; the outer bins are open-ended in use.

    Raises
    ------
    ValueError
        If there are fewer distinct finite values than ``n_bins`` or k-means leaves a
        cluster empty.
    """
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    v = v[np.isfinite(v)]
    if len(np.unique(v)) < max(n_bins, 2):
        raise ValueError(f"k-means over S2T needs >= {max(n_bins, 2)} distinct values")
    centroids, _ = kmeans2(v[:, None], n_bins, minit="++", rng=rng)
    c = np.unique(centroids[:, 0])
    if len(c) != n_bins:
        raise ValueError(f"k-means produced {len(c)} distinct clusters, asked for {n_bins}")
    mids = (c[1:] + c[:-1]) / 2.0
    lo = min(v.min(), mids[0] - 1e-9) if n_bins > 1 else v.min()
    hi = max(v.max(), mids[-1] + 1e-9) if n_bins > 1 else v.max()
    if hi <= lo:
        hi = lo + 1e-9
    return np.concatenate([[lo], mids, [hi]])


def empty_arrays(
    shape: tuple[int, ...], spec: GallerySpec, dim: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Zeroed gallery arrays for ``shape`` tracks.

    Returns
    -------
    bins : ndarray, shape (*shape, L, D), float32
    counts : ndarray, shape (*shape, L), int64
    mean : ndarray, shape (*shape, D), float32
    n_mean : ndarray, shape (*shape,), int64
    """
    L = spec.slots
    return (
        np.zeros((*shape, L, dim), np.float32),
        np.zeros((*shape, L), np.int64),
        np.zeros((*shape, dim), np.float32),
        np.zeros(shape, np.int64),
    )


def gallery_add(
    arrays: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    index: tuple[np.ndarray, ...],
    features: np.ndarray,
    slot: np.ndarray,
    spec: GallerySpec,
    unique: bool = False,
) -> None:
    """Add features to the galleries at ``index`` in place (running means).

    Parameters
    ----------
    arrays : tuple
        ``(bins, counts, mean, n_mean)`` as from :func:`empty_arrays`.
    index : tuple of ndarray, each shape (k,)
        Integer index into the leading (track) axes, one entry per feature. For ``full``
        galleries no track may appear twice in one call; other kinds accept repeats.
    features : ndarray, shape (k, D)
    slot : ndarray, shape (k,), int64
        Bins from :meth:`GallerySpec.assign`; -1 adds to the overall mean only.
    spec : GallerySpec
    unique : bool
        Promise that no track appears twice in ``index`` (a faster path).
    """
    bins, counts, mean, n_mean = arrays
    f = np.asarray(features, dtype=np.float32)
    if len(f) == 0:
        return
    _running_mean_at(mean, n_mean, index, f, unique)
    if spec.kind == "full":
        ring = (n_mean[index] - 1) % spec.budget  # n_mean already counts this feature
        full_index = (*index, ring)
        bins[full_index] = f
        counts[full_index] = 1
        return
    ok = slot >= 0
    _running_mean_at(bins, counts, (*(i[ok] for i in index), slot[ok]), f[ok], unique)


def _running_mean_at(
    means: np.ndarray,
    counts: np.ndarray,
    index: tuple[np.ndarray, ...],
    f: np.ndarray,
    unique: bool = False,
) -> None:
    """Fold rows ``f (k, D)`` into ``means[index]`` / ``counts[index]`` (repeats allowed
    unless ``unique``)."""
    if len(f) == 0:
        return
    if unique:
        new = counts[index] + 1
        means[index] += (f - means[index]) / new[:, None]
        counts[index] = new
        return
    flat = np.ravel_multi_index(index, counts.shape)
    uniq, inv = np.unique(flat, return_inverse=True)
    sums = np.zeros((len(uniq), f.shape[1]), np.float32)
    np.add.at(sums, inv, f)
    hits = np.bincount(inv, minlength=len(uniq))
    ui = np.unravel_index(uniq, counts.shape)
    new = counts[ui] + hits
    means[ui] = means[ui] + (sums - hits[:, None] * means[ui]) / new[:, None]
    counts[ui] = new


def running_mean_rows(
    means: np.ndarray, counts: np.ndarray, rows: np.ndarray, f: np.ndarray
) -> np.ndarray:
    """Fold ``f (k, D)`` into the distinct rows ``rows (k,)`` of ``means (M, D)`` and
    ``counts (M,)`` in place; returns the updated means ``(k, D)``.

    The same numbers as :func:`gallery_add`'s ``unique=True`` path, with one gather fewer.
    """
    new = counts[rows] + 1
    m = means[rows]
    m += (f - m) / new[:, None]
    means[rows] = m
    counts[rows] = new
    return m


def _pairwise_sq(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Squared distances ``(..., M, N)`` between rows of ``a (..., M, D)`` and ``b (N, D)``."""
    a32 = np.asarray(a, np.float32)
    b32 = np.asarray(b, np.float32)
    lead = a32.shape[:-1]
    cross = (a32.reshape(-1, a32.shape[-1]) @ b32.T).reshape(*lead, len(b32))
    d2 = (a32 * a32).sum(-1)[..., None] + (b32 * b32).sum(-1) - 2.0 * cross
    return np.maximum(d2, 0.0)


def min_bin_distance(
    arrays: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], features: np.ndarray
) -> np.ndarray:
    """Within-sensor distance from each detection to each track's closest non-empty bin.

    Parameters
    ----------
    arrays : tuple
        ``(bins (..., L, D), counts (..., L), mean (..., D), n_mean (...,))``.
    features : ndarray, shape (N, D)

    Returns
    -------
    ndarray, shape (..., N), float64
        ``min_l ‖f_j - η_l‖`` over non-empty bins; the overall-mean distance for tracks with
        no non-empty bin; ``inf`` for tracks with no feature.
    """
    bins, counts, mean, n_mean = arrays
    d2 = _pairwise_sq(bins, features)  # (..., L, N)
    d2 = np.where((counts > 0)[..., None], d2, np.inf).min(axis=-2)
    no_bin = ~(counts > 0).any(axis=-1)
    if no_bin.any():
        dm = _pairwise_sq(mean[no_bin][:, None, :], features)[:, 0, :]
        dm[n_mean[no_bin] == 0] = np.inf
        d2[no_bin] = dm
    return np.sqrt(d2.astype(np.float64))


def cross_distance(
    bins_a: np.ndarray,
    counts_a: np.ndarray,
    bins_b: np.ndarray,
    counts_b: np.ndarray,
    kind: str,
) -> np.ndarray:
    """Distance between the galleries of two sensors (see the module doc for the rule).

    Parameters
    ----------
    bins_a : ndarray, shape (ka, L, D)
    counts_a : ndarray, shape (ka, L)
    bins_b : ndarray, shape (kb, L, D)
    counts_b : ndarray, shape (kb, L)
    kind : str
        Gallery kind of both sides.

    Returns
    -------
    ndarray, shape (ka, kb), float64
        ``inf`` where either gallery is empty.
    """
    if kind not in GALLERY_KINDS:
        raise ValueError(f"unknown gallery kind {kind!r}")
    if bins_a.shape[1:] != bins_b.shape[1:]:
        raise ValueError(f"gallery shapes differ: {bins_a.shape[1:]} vs {bins_b.shape[1:]}")
    ha, hb = counts_a > 0, counts_b > 0
    ka, L, D = bins_a.shape
    kb = bins_b.shape[0]
    if kind in ("full", "random"):
        d2 = _pairwise_sq(bins_a.reshape(ka * L, D), bins_b.reshape(kb * L, D))
        d2 = d2.reshape(ka, L, kb, L)
        mask = ha[:, :, None, None] & hb[None, None, :, :]
        return np.sqrt(np.where(mask, d2, np.inf).min(axis=(1, 3)).astype(np.float64))
    from trackers.gallery_kernel import shared_bin_sq

    a = np.ascontiguousarray(bins_a, np.float64)
    b = np.ascontiguousarray(bins_b, np.float64)
    # squared distances only where both galleries hold the bin, each summed as NumPy sums
    # the full (ka, kb, L, D) difference over D and then over L (compiled: the same bits)
    sum_sq, n_shared = shared_bin_sq(a, ha, b, hb)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.sqrt(L * sum_sq / n_shared)
    empty = (~ha.any(-1))[:, None] | (~hb.any(-1))[None, :]
    fall = (n_shared == 0) & ~empty
    if fall.any():  # no shared bin: distance of the weighted means
        ma, mb = _weighted_mean(a, counts_a), _weighted_mean(b, counts_b)
        fi, fj = np.nonzero(fall)
        d[fi, fj] = np.sqrt(L * ((ma[fi] - mb[fj]) ** 2).sum(-1))
    return np.where(empty, np.inf, d)


def _weighted_mean(bins: np.ndarray, counts: np.ndarray) -> np.ndarray:
    total = counts.sum(-1)
    s = (bins * counts[..., None]).sum(-2)
    return s / np.maximum(total, 1)[:, None]


class Gallery:
    """The gallery of one track (a view over the batched arrays with no leading axes).

    Parameters
    ----------
    spec : GallerySpec
    dim : int
        Feature dimension ``D``.
    rng : numpy.random.Generator, optional
        Bins of a ``random`` gallery.
    """

    def __init__(self, spec: GallerySpec, dim: int, rng: np.random.Generator | None = None):
        self.spec = spec
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self._arrays = empty_arrays((1,), spec, dim)

    @property
    def bins(self) -> np.ndarray:
        """Per-slot mean features, shape (L, D), float32 (zeros where empty)."""
        return self._arrays[0][0]

    @property
    def counts(self) -> np.ndarray:
        """Features averaged into each slot, shape (L,)."""
        return self._arrays[1][0]

    @property
    def mean(self) -> np.ndarray:
        """Mean of every feature added, shape (D,)."""
        return self._arrays[2][0]

    def add(self, features: np.ndarray, s2t: np.ndarray | None = None) -> None:
        """Add features ``(n, D)`` with their S2T ratios ``(n,)`` (NaN / None = undefined)."""
        f = np.asarray(features, np.float32).reshape(-1, self.bins.shape[1])
        r = np.full(len(f), np.nan) if s2t is None else np.asarray(s2t, np.float64)
        slots = self.spec.assign(r, self.rng)
        for row, slot in zip(f, slots, strict=True):  # one at a time: ring order for ``full``
            gallery_add(self._arrays, (np.zeros(1, np.int64),), row[None], slot[None], self.spec)

    def distance(self, features: np.ndarray) -> np.ndarray:
        """Within-sensor distances ``(N,)`` from features ``(N, D)`` to the closest bin."""
        return min_bin_distance(self._arrays, np.asarray(features, np.float32))[0]
