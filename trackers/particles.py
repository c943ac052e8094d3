"""The stacked track state of all hypotheses of a Rao-Blackwellized particle filter.

Every hypothesis holds the same number ``C`` of track *slots*; ``alive`` says which slots hold a
track. Arrays have leading axes ``(n_h, C)`` so a whole frame's prediction, update, birth and
resampling are single numpy operations.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from trackers.gallery import GallerySpec, empty_arrays


@dataclass
class ParticleTracks:
    """Tracks of ``n_h`` hypotheses in ``C`` slots each.

    Attributes
    ----------
    x : ndarray, shape (n_h, C, 6)
        CV Kalman means ``[x, ẋ, y, ẏ, w, h]`` (centre in px, velocity in px/s, size in px).
    P : ndarray, shape (n_h, C, 6, 6)
        Kalman covariances.
    alive : ndarray, shape (n_h, C), bool
    label : ndarray, shape (n_h, C), int64
        Birth label, shared by every hypothesis that made the same birth.
    hits : ndarray, shape (n_h, C), int64
        Detections assigned so far.
    since : ndarray, shape (n_h, C), int64
        Frames since the last assigned detection (0 = assigned this frame).
    confirmed : ndarray, shape (n_h, C), bool
        Reached ``min_hits`` consecutive hits.
    last_frame : ndarray, shape (n_h, C), int64
        Frame of the last assigned detection.
    bins, counts, mean, n_mean : ndarray
        Gallery arrays ``(n_h, C, L, D)``, ``(n_h, C, L)``, ``(n_h, C, D)``, ``(n_h, C)``
        (``D = 0`` until the first features arrive).
    """

    x: np.ndarray
    P: np.ndarray
    alive: np.ndarray
    label: np.ndarray
    hits: np.ndarray
    since: np.ndarray
    confirmed: np.ndarray
    last_frame: np.ndarray
    bins: np.ndarray
    counts: np.ndarray
    mean: np.ndarray
    n_mean: np.ndarray

    @classmethod
    def empty(cls, n_hypotheses: int, capacity: int, spec: GallerySpec, dim: int) -> ParticleTracks:
        """No tracks, ``capacity`` free slots per hypothesis, galleries of dimension ``dim``."""
        shape = (n_hypotheses, capacity)
        bins, counts, mean, n_mean = empty_arrays(shape, spec, dim)
        return cls(
            x=np.zeros((*shape, 6)),
            P=np.broadcast_to(np.eye(6), (*shape, 6, 6)).copy(),
            alive=np.zeros(shape, bool),
            label=np.full(shape, -1, np.int64),
            hits=np.zeros(shape, np.int64),
            since=np.zeros(shape, np.int64),
            confirmed=np.zeros(shape, bool),
            last_frame=np.zeros(shape, np.int64),
            bins=bins,
            counts=counts,
            mean=mean,
            n_mean=n_mean,
        )

    @property
    def capacity(self) -> int:
        """Slots per hypothesis ``C``."""
        return self.alive.shape[1]

    @property
    def gallery(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(bins, counts, mean, n_mean)`` for the gallery functions (views, mutable)."""
        return self.bins, self.counts, self.mean, self.n_mean

    def take(self, ancestors: np.ndarray) -> ParticleTracks:
        """New state whose hypothesis ``i`` copies hypothesis ``ancestors[i]``."""
        return ParticleTracks(**{f.name: getattr(self, f.name)[ancestors] for f in fields(self)})

    def grown(self, capacity: int) -> ParticleTracks:
        """Copy with ``capacity`` slots per hypothesis (new slots free)."""
        extra = capacity - self.capacity
        if extra <= 0:
            return self
        out = {}
        for f in fields(self):
            a = getattr(self, f.name)
            pad = np.zeros((a.shape[0], extra, *a.shape[2:]), a.dtype)
            if f.name == "P":
                pad[...] = np.eye(6)
            elif f.name == "label":
                pad[...] = -1
            out[f.name] = np.concatenate([a, pad], axis=1)
        return ParticleTracks(**out)

    def with_feature_dim(self, spec: GallerySpec, dim: int) -> ParticleTracks:
        """Copy with empty galleries of dimension ``dim`` (existing tracks keep no features)."""
        bins, counts, mean, n_mean = empty_arrays(self.alive.shape, spec, dim)
        out = self.take(np.arange(self.alive.shape[0]))
        out.bins, out.counts, out.mean, out.n_mean = bins, counts, mean, n_mean
        return out

    def clear_gallery(self, h: np.ndarray, t: np.ndarray) -> None:
        """Empty the galleries of slots ``(h, t)`` (index arrays of equal length)."""
        self.bins[h, t] = 0.0
        self.counts[h, t] = 0
        self.mean[h, t] = 0.0
        self.n_mean[h, t] = 0

    def free_slots(self, births: np.ndarray) -> tuple[ParticleTracks, np.ndarray, np.ndarray]:
        """Choose free slots for births, growing the capacity if needed.

        Parameters
        ----------
        births : ndarray, shape (n_h, N), bool
            Detection ``j`` starts a new track in hypothesis ``p``.

        Returns
        -------
        state : ParticleTracks
            ``self`` or a grown copy.
        hypothesis, slot : ndarray, shape (n_births,), int64
            Where each birth goes, in row-major order of ``births``.
        """
        state = self
        need = births.sum(axis=1)
        n_free = (~state.alive).sum(axis=1)
        if (need > n_free).any():
            short = int((need - n_free).max())
            state = state.grown(max(2 * state.capacity, state.capacity + short))
        order = np.argsort(state.alive, axis=1, kind="stable")  # free slots first
        hypothesis, det = np.nonzero(births)
        rank = np.cumsum(births, axis=1)[hypothesis, det] - 1
        return state, hypothesis, order[hypothesis, rank]
