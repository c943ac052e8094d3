"""Tracking algorithms usable on any detection stream (no SimPy, no network).

Five-line use on a MOTChallenge ``det.txt``::

    from trackers import make_tracker
    from trackers.io import read_detections          # per-frame Detections
    tracker = make_tracker("sort")
    for frame, dets in read_detections("det/det.txt"):
        out = tracker.step(dets, dt=1 / 30)
"""

from trackers.registry import available_trackers, make_tracker, register_tracker
from trackers.types import Detections, GallerySnapshot, TrackFrame

__all__ = [
    "Detections",
    "GallerySnapshot",
    "TrackFrame",
    "available_trackers",
    "make_tracker",
    "register_tracker",
]
