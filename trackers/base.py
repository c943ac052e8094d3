"""The tracker interface every registered tracker implements."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from trackers.gallery import GallerySpec
from trackers.types import Detections, GallerySnapshot, TrackFrame


class Tracker(ABC):
    """A single-camera multi-target tracker.

    Parameters
    ----------
    rng : numpy.random.Generator, optional
        The tracker's own random stream. Deterministic trackers ignore it.
    **params
        Tracker-specific parameters, declared by each subclass's ``__init__``.
    """

    def __init__(self, rng: np.random.Generator | None = None) -> None:
        self.rng = rng if rng is not None else np.random.default_rng(0)

    @abstractmethod
    def step(self, detections: Detections, dt: float) -> TrackFrame:
        """Advance one frame.

        Parameters
        ----------
        detections : Detections
            This frame's detections (possibly empty).
        dt : float
            Seconds since the previous frame (> 0).
        """

    @abstractmethod
    def reset(self) -> None:
        """Forget every track (used when a crashed node restarts)."""

    def gallery(self) -> GallerySnapshot:
        """Galleries of the current confirmed tracks; trackers without appearance
        return an empty snapshot."""
        return GallerySnapshot.empty()

    def gallery_spec(self) -> GallerySpec | None:
        """How :meth:`gallery` bins features, or None when the tracker keeps no gallery
        a node could share (fusion then builds galleries from the tracker's output)."""
        return None
