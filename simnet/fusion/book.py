"""Per-track galleries kept by a node, built from any tracker's output.

A tracker reports, per output track, the detection it was matched to
(``TrackFrame.det_index``); a :class:`TrackBook` folds those detections' features into
the track's gallery (the representation of the fusion policy), so every registered
tracker can share galleries whatever it keeps inside. Storage is batched
(``bins (cap, L, D)``) and grows by doubling.

A track no reader can select again (unseen for longer than the fusion's windows) is
dropped by :meth:`TrackBook.trim`, so a book holds the live tracks plus a window, not
every track of the run; only the ids and first sightings of dropped tracks are kept.
"""

from __future__ import annotations

import numpy as np

from trackers.gallery import GallerySpec, empty_arrays, gallery_add

#: Fewest droppable rows for which :meth:`TrackBook.trim` compacts the book (it also waits
#: for a quarter of the rows, so compaction costs O(1) per track).
MIN_TRIM = 64


class TrackBook:
    """Galleries, lifetimes and last boxes of tracks, keyed by track id.

    Parameters
    ----------
    spec : GallerySpec
        The representation (shared by every node so slots correspond).
    rng : numpy.random.Generator
        Bin draws of ``random`` galleries.
    """

    def __init__(self, spec: GallerySpec, rng: np.random.Generator) -> None:
        self.spec = spec
        self.rng = rng
        self.rows: dict[int, int] = {}
        self.dim: int | None = None
        self._cap = 0
        self.arrays: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
        self.ids = np.zeros(0, np.int64)
        self.first_seen = np.zeros(0)
        self.last_seen = np.zeros(0)
        self.last_frame = np.zeros(0, np.int64)
        self.boxes = np.zeros((0, 4), np.float32)
        self.retired_ids = np.zeros(0, np.int64)  # dropped tracks, ascending
        self.retired_first = np.zeros(0)  # their first sightings, s
        self.revived = 0  # dropped tracks that came back (see trim)
        #: changes whenever any row's contents or order may have changed
        self.version = 0

    def __len__(self) -> int:
        return len(self.rows)

    def _grow(self, need: int, dim: int) -> None:
        if self.arrays is None:
            self.dim = dim
        if need <= self._cap:
            return
        cap = max(16, 2 * self._cap, need)
        new = empty_arrays((cap,), self.spec, dim)
        if self.arrays is not None:
            for dst, src in zip(new, self.arrays, strict=True):
                dst[: self._cap] = src
        self.arrays = new
        n = self._cap
        self.ids = np.concatenate([self.ids, np.zeros(cap - n, np.int64)])
        self.first_seen = np.concatenate([self.first_seen, np.zeros(cap - n)])
        self.last_seen = np.concatenate([self.last_seen, np.zeros(cap - n)])
        self.last_frame = np.concatenate([self.last_frame, np.zeros(cap - n, np.int64)])
        self.boxes = np.concatenate([self.boxes, np.zeros((cap - n, 4), np.float32)])
        self._cap = cap

    def add(
        self,
        frame: int,
        t: float,
        track_ids: np.ndarray,
        boxes: np.ndarray,
        features: np.ndarray,
        s2t: np.ndarray,
        fold: bool = True,
    ) -> None:
        """Fold one frame's features into their tracks' galleries.

        Parameters
        ----------
        frame : int
        t : float
            Time of the frame, s.
        track_ids : ndarray, shape (n,), int64
            Track of each feature, each at most once.
        boxes : ndarray, shape (n, 4)
            Box of each track this frame, px.
        features : ndarray, shape (n, D), float32
        s2t : ndarray, shape (n,)
            S2T ratio of each detection (NaN where undefined).
        fold : bool
            False: note lifetimes and boxes only; the galleries come from the tracker
            (:meth:`set_galleries`).
        """
        if len(track_ids) == 0:
            return
        self.version += 1
        self._grow(len(self.rows) + len(track_ids), features.shape[1])
        rows = np.empty(len(track_ids), np.int64)
        for i, tid in enumerate(track_ids.tolist()):
            row = self.rows.get(tid)
            if row is None:
                row = self.rows[tid] = len(self.rows)
                self.ids[row] = tid
                self.first_seen[row] = self._first_sighting(tid, t)
            rows[i] = row
        assert self.arrays is not None
        if fold:
            slots = self.spec.assign(s2t, self.rng)
            gallery_add(self.arrays, (rows,), features, slots, self.spec)
        self.last_seen[rows] = t
        self.last_frame[rows] = frame
        self.boxes[rows] = boxes

    def set_galleries(
        self,
        track_ids: np.ndarray,
        bins: np.ndarray,
        counts: np.ndarray,
        mean: np.ndarray,
        n_mean: np.ndarray,
    ) -> None:
        """Replace the galleries of known tracks by the tracker's own (unknown ids are
        skipped: a track enters the book when the tracker first reports it).

        Parameters
        ----------
        track_ids : ndarray, shape (k,), int64
        bins : ndarray, shape (k, L, D)
        counts : ndarray, shape (k, L), int64
        mean : ndarray, shape (k, D)
            Overall running mean of each track's features.
        n_mean : ndarray, shape (k,), int64
            Features averaged into ``mean``.
        """
        if self.arrays is None or len(track_ids) == 0:
            return
        pick = [(i, self.rows[t]) for i, t in enumerate(track_ids.tolist()) if t in self.rows]
        if not pick:
            return
        self.version += 1
        src, dst = (np.array(v, np.int64) for v in zip(*pick, strict=True))
        b, c, m, n = self.arrays
        b[dst], c[dst], m[dst], n[dst] = bins[src], counts[src], mean[src], n_mean[src]

    def active_rows(self, frame: int, max_age: int) -> np.ndarray:
        """Rows of tracks updated within ``max_age`` frames of ``frame``, oldest id first."""
        n = len(self.rows)
        return np.flatnonzero(frame - self.last_frame[:n] <= max_age)

    def n_features(self, rows: np.ndarray) -> np.ndarray:
        """Features ``(k,)`` folded into each of ``rows`` (including undefined-S2T ones)."""
        if self.arrays is None:
            return np.zeros(len(rows), np.int64)
        return self.arrays[3][rows]

    def bins(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(bins (k, L, D), counts (k, L))`` of ``rows``."""
        if self.arrays is None:
            return np.zeros((0, self.spec.slots, 0), np.float32), np.zeros((0, self.spec.slots))
        return self.arrays[0][rows], self.arrays[1][rows]

    # --- dropping tracks no reader selects again ------------------------------------------

    def trim(self, t: float, ttl: float, frame: int | None = None, max_age: int = 0) -> np.ndarray:
        """Drop the tracks unseen since before ``t - ttl`` (and, with ``frame``, not
        updated within ``max_age`` frames of it); returns their ids.

        The fusion reads a book only through tracks seen at or after ``t' - ttl`` or
        updated within ``max_age`` frames of ``frame'``, at later times ``t' >= t`` and
        frames ``frame' >= frame``: a dropped track is never selected again. The rows
        left keep their order (every selection returns the same tracks in the same
        order). Compaction waits for :data:`MIN_TRIM` droppable rows and a quarter of
        the book. A dropped track reported again (a tracker coasting it for longer than
        both windows) starts a new gallery with its first sighting kept
        (:attr:`revived` counts them).
        """
        n = len(self.rows)
        if n < MIN_TRIM:  # fewer rows than a compaction needs: nothing to drop
            return np.zeros(0, np.int64)
        dead = self.last_seen[:n] < t - ttl
        if frame is not None:
            dead &= frame - self.last_frame[:n] > max_age
        k = int(dead.sum())
        if k == 0 or k < max(MIN_TRIM, n // 4) or self.arrays is None:
            return np.zeros(0, np.int64)
        self.version += 1
        gone = self.ids[:n][dead].copy()
        self._retire(gone, self.first_seen[:n][dead])
        keep = np.flatnonzero(~dead)
        m = len(keep)
        columns = (*self.arrays, self.ids, self.first_seen, self.last_seen, self.last_frame)
        for a in (*columns, self.boxes):
            a[:m] = a[keep]
            a[m:n] = 0  # rows beyond the book are zero, as a fresh allocation
        self.rows = {tid: i for i, tid in enumerate(self.ids[:m].tolist())}
        if self._cap > 4 * max(m, 16):
            self._shrink(max(16, 2 * m))
        return gone

    def _shrink(self, cap: int) -> None:
        """Reallocate to ``cap`` rows (>= the rows in use)."""
        assert self.arrays is not None
        self.arrays = tuple(a[:cap].copy() for a in self.arrays)  # type: ignore[assignment]
        self.ids, self.first_seen = self.ids[:cap].copy(), self.first_seen[:cap].copy()
        self.last_seen, self.last_frame = self.last_seen[:cap].copy(), self.last_frame[:cap].copy()
        self.boxes = self.boxes[:cap].copy()
        self._cap = cap

    def _retire(self, ids: np.ndarray, first_seen: np.ndarray) -> None:
        all_ids = np.concatenate([self.retired_ids, ids])
        order = np.argsort(all_ids, kind="stable")
        self.retired_ids = all_ids[order]
        self.retired_first = np.concatenate([self.retired_first, first_seen])[order]

    def _first_sighting(self, tid: int, t: float) -> float:
        """``t`` for a new track; a dropped track's own first sighting if it comes back."""
        ids = self.retired_ids
        if not len(ids):
            return t
        j = int(np.searchsorted(ids, tid))
        if j == len(ids) or ids[j] != tid:
            return t
        first = float(self.retired_first[j])
        self.retired_ids = np.delete(ids, j)
        self.retired_first = np.delete(self.retired_first, j)
        self.revived += 1
        return first
