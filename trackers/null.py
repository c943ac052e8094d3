"""The null tracker: outputs nothing. Used for network-only benchmarks."""

from __future__ import annotations

from trackers.base import Tracker
from trackers.registry import register_tracker
from trackers.types import Detections, TrackFrame


@register_tracker("none")
class NullTracker(Tracker):
    """Ignores every detection and reports no tracks."""

    def step(self, detections: Detections, dt: float) -> TrackFrame:
        return TrackFrame.empty()

    def reset(self) -> None:
        return None
