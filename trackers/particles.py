"""The track state of all hypotheses of a Rao-Blackwellized particle filter.

Hypotheses mostly agree: the same person is usually tracked by the same Kalman state and
gallery in most of them. So the distinct track states live once in a :class:`TrackPool`
(rows, copy-on-update), and every hypothesis holds ``C`` *slots* that refer to pool rows
(:class:`ParticleTracks`). Predictions, gating and appearance distances are computed once
per pool row; an update writes a new row per distinct (row, detection) pair; branching
hypotheses copies slot tables only. Unreferenced rows are dropped by :meth:`compact`.

A track's gallery (:mod:`trackers.gallery`) is stored as ``L + 1`` running means: its ``L``
bins and, last, the mean of all its features, so one running-mean update serves both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from trackers.arrays import nonzero
from trackers.gallery import GallerySpec, running_mean_rows

_ROW_FIELDS: tuple[str, ...] = ("x", "P", "label", "hits", "since", "gal", "gal_n", "bin_sq")


@dataclass
class TrackPool:
    """Distinct track states; rows ``0 .. n - 1`` are in use, the rest is spare capacity.

    Attributes
    ----------
    x : ndarray, shape (cap, 6)
        CV Kalman means ``[x, ẋ, y, ẏ, w, h]`` (centre in px, velocity in px/s, size in px).
    P : ndarray, shape (cap, 6, 6)
        Kalman covariances.
    label : ndarray, shape (cap,), int64
        Birth label of the track (one per birth, shared by the hypotheses that made it).
    hits : ndarray, shape (cap,), int64
        Detections assigned so far (confirmed once ``hits >= min_hits``: a tentative track
        dies on its first miss, so these hits are consecutive).
    since : ndarray, shape (cap,), int64
        Frames since the last assigned detection (0 = assigned this frame).
    gal : ndarray, shape (cap, L + 1, D), float32
        Gallery running means: the ``L`` bins, then the overall mean (``D = 0`` until the
        first features arrive).
    gal_n : ndarray, shape (cap, L + 1), int64
        Features averaged into each of them.
    bin_sq : ndarray, shape (cap, L), float32
        Squared norms ``‖η_l‖²`` of the bins, ``inf`` for empty bins (kept with them, for
        distances: an empty bin is then never the closest).
    n : int
        Rows in use.
    """

    x: np.ndarray
    P: np.ndarray
    label: np.ndarray
    hits: np.ndarray
    since: np.ndarray
    gal: np.ndarray
    gal_n: np.ndarray
    bin_sq: np.ndarray
    n: int = 0

    @classmethod
    def empty(cls, spec: GallerySpec, dim: int, capacity: int = 32) -> TrackPool:
        """No rows in use, ``capacity`` spare rows, galleries of dimension ``dim``."""
        n_bins = spec.slots
        return cls(
            x=np.zeros((capacity, 6)),
            P=np.broadcast_to(np.eye(6), (capacity, 6, 6)).copy(),
            label=np.full(capacity, -1, np.int64),
            hits=np.zeros(capacity, np.int64),
            since=np.zeros(capacity, np.int64),
            gal=np.zeros((capacity, n_bins + 1, dim), np.float32),
            gal_n=np.zeros((capacity, n_bins + 1), np.int64),
            bin_sq=np.full((capacity, n_bins), np.inf, np.float32),
        )

    @property
    def capacity(self) -> int:
        return len(self.label)

    @property
    def dim(self) -> int:
        """Feature dimension ``D`` of the galleries."""
        return self.gal.shape[2]

    def bins(self, rows: np.ndarray) -> np.ndarray:
        """Gallery bins ``(k, L, D)`` of ``rows (k,)`` (a copy)."""
        return self.gal[rows, :-1]

    def reserve(self, k: int) -> int:
        """Claim ``k`` new rows (growing the capacity if needed); returns the first one."""
        first = self.n
        if first + k > self.capacity:
            self._grow(max(2 * self.capacity, first + k))
        self.n = first + k
        return first

    def _grow(self, capacity: int) -> None:
        for name in _ROW_FIELDS:
            a = getattr(self, name)
            pad = np.zeros((capacity - len(a), *a.shape[1:]), a.dtype)
            if name == "bin_sq":
                pad[...] = np.inf
            elif name == "P":
                pad[...] = np.eye(6)
            setattr(self, name, np.concatenate([a, pad]))

    def compact(self, keep: np.ndarray) -> None:
        """Keep only ``rows[keep]`` (in order), as rows ``0 .. len(keep) - 1``."""
        for name in _ROW_FIELDS:
            a = getattr(self, name)
            a[: len(keep)] = a[keep]
        self.n = len(keep)

    def copy_rows(self, dst: slice, src: np.ndarray) -> None:
        """Copy the label, hits and gallery of rows ``src`` into the rows ``dst``."""
        for name in ("label", "hits", "gal", "gal_n", "bin_sq"):
            a = getattr(self, name)
            a[dst] = a[src]

    def new_tracks(self, dst: slice, x: np.ndarray, P: np.ndarray, labels: np.ndarray) -> None:
        """Start tracks in rows ``dst``: one hit, empty galleries."""
        self.x[dst], self.P[dst], self.label[dst] = x, P, labels
        self.hits[dst] = 1
        self.since[dst] = 0
        self.gal[dst] = 0.0
        self.gal_n[dst] = 0
        self.bin_sq[dst] = np.inf

    def add_features(
        self, rows: slice, features: np.ndarray, bin_of: np.ndarray, spec: GallerySpec
    ) -> None:
        """Fold one feature per row into the galleries of ``rows``, in place.

        The same numbers as :func:`trackers.gallery.gallery_add` (with ``unique=True``), plus
        the bins' squared norms.

        Parameters
        ----------
        rows : slice
            ``k`` consecutive rows.
        features : ndarray, shape (k, D)
        bin_of : ndarray, shape (k,), int64
            Bins from :meth:`GallerySpec.assign` (-1: overall mean only).
        spec : GallerySpec
        """
        f = np.asarray(features, dtype=np.float32)
        k = len(f)
        if k == 0:
            return
        n_bins = self.gal.shape[1] - 1  # L; the overall mean is at L
        gal = self.gal.reshape(-1, self.gal.shape[2])
        gal_n, bin_sq = self.gal_n.reshape(-1), self.bin_sq.reshape(-1)
        row = np.arange(rows.start, rows.stop)
        base = row * (n_bins + 1)
        if spec.kind == "full":
            running_mean_rows(gal, gal_n, base + n_bins, f)
            ring = (gal_n[base + n_bins] - 1) % spec.budget
            gal[base + ring] = f
            gal_n[base + ring] = 1
            bin_sq[row * n_bins + ring] = np.add.reduce(f * f, axis=1)
            return
        ok = bin_of >= 0
        if ok.all():
            flat = np.concatenate((base + n_bins, base + bin_of))
            upd = running_mean_rows(gal, gal_n, flat, np.concatenate((f, f)))[k:]
            bin_sq[row * n_bins + bin_of] = np.add.reduce(upd * upd, axis=1)
            return
        running_mean_rows(gal, gal_n, base + n_bins, f)
        upd = running_mean_rows(gal, gal_n, base[ok] + bin_of[ok], f[ok])
        bin_sq[row[ok] * n_bins + bin_of[ok]] = np.add.reduce(upd * upd, axis=1)

    def start_galleries(
        self, rows: slice, features: np.ndarray, bin_of: np.ndarray, spec: GallerySpec
    ) -> None:
        """:meth:`add_features` on the empty galleries of tracks just started
        (:meth:`new_tracks`), written directly: a running mean of one feature is the
        feature itself (with ``-0`` read as ``+0``, as ``0 + f`` gives), counted once.

        Parameters as in :meth:`add_features`.
        """
        f = np.asarray(features, dtype=np.float32)
        if len(f) == 0:
            return
        n_bins = self.gal.shape[1] - 1  # L; the overall mean is at L
        g = f + np.float32(0.0)
        self.gal[rows, n_bins] = g
        self.gal_n[rows, n_bins] = 1
        if spec.kind == "full":  # the ring's first slot holds the feature as given
            self.gal[rows, 0] = f
            self.gal_n[rows, 0] = 1
            self.bin_sq[rows, 0] = np.add.reduce(f * f, axis=1)
            return
        ok = bin_of >= 0
        row = np.arange(rows.start, rows.stop)[ok]
        g = g[ok]
        self.gal[row, bin_of[ok]] = g
        self.gal_n[row, bin_of[ok]] = 1
        self.bin_sq[row, bin_of[ok]] = np.add.reduce(g * g, axis=1)

    def with_feature_dim(self, spec: GallerySpec, dim: int) -> TrackPool:
        """Copy with empty galleries of dimension ``dim`` (existing tracks keep no features)."""
        empty = TrackPool.empty(spec, dim, self.capacity)
        out = TrackPool(*(getattr(self, name).copy() for name in _ROW_FIELDS), n=self.n)
        out.gal, out.gal_n, out.bin_sq = empty.gal, empty.gal_n, empty.bin_sq
        return out


@dataclass
class ParticleTracks:
    """Tracks of ``n_h`` hypotheses in ``C`` slots each, as rows of a shared pool.

    Attributes
    ----------
    pool : TrackPool
    ref : ndarray, shape (n_h, C), int64
        Pool row of each slot, -1 for a free slot.
    """

    pool: TrackPool
    ref: np.ndarray

    @classmethod
    def empty(cls, n_hypotheses: int, capacity: int, spec: GallerySpec, dim: int) -> ParticleTracks:
        """No tracks, ``capacity`` free slots per hypothesis, galleries of dimension ``dim``."""
        return cls(TrackPool.empty(spec, dim), np.full((n_hypotheses, capacity), -1, np.int64))

    @property
    def capacity(self) -> int:
        """Slots per hypothesis ``C``."""
        return self.ref.shape[1]

    @property
    def alive(self) -> np.ndarray:
        """Slots holding a track ``(n_h, C)``."""
        return self.ref >= 0

    def take(self, ancestors: np.ndarray) -> ParticleTracks:
        """New state whose hypothesis ``i`` copies hypothesis ``ancestors[i]`` (same pool)."""
        return ParticleTracks(self.pool, self.ref[ancestors])

    def compact(self) -> None:
        """Drop the pool rows no slot refers to (renumbering the others)."""
        alive = self.ref >= 0
        held = np.bincount(self.ref[alive], minlength=self.pool.n) > 0
        keep = held.nonzero()[0]
        self.pool.compact(keep)
        self.ref[alive] = (held.cumsum() - 1)[self.ref[alive]]

    def free_slots(self, births: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Choose free slots for births, growing the capacity (in place) if needed.

        Parameters
        ----------
        births : ndarray, shape (n_h, N), bool
            Detection ``j`` starts a new track in hypothesis ``p``.

        Returns
        -------
        hypothesis, slot : ndarray, shape (n_births,), int64
            Where each birth goes, in row-major order of ``births``.
        """
        alive = self.ref >= 0
        need = np.add.reduce(births, axis=1)
        n_free = self.capacity - np.add.reduce(alive, axis=1)
        if (need > n_free).any():
            short = int((need - n_free).max())
            extra = max(self.capacity, short)
            self.ref = np.concatenate([self.ref, np.full((len(self.ref), extra), -1)], axis=1)
            alive = self.ref >= 0
        order = alive.argsort(axis=1, kind="stable")  # free slots first
        hypothesis, det = nonzero(births)
        rank = births.cumsum(axis=1)[hypothesis, det] - 1
        return hypothesis, order[hypothesis, rank]
