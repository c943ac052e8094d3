"""The null tracker: outputs nothing. Used for network-only benchmarks."""

from __future__ import annotations

from trackers.base import Tracker
from trackers.registry import register_tracker
from trackers.types import Detections, TrackFrame


@register_tracker("none")
class NullTracker(Tracker):
    """Ignores every detection and reports no tracks."""

    _EMPTY = TrackFrame.empty()  # immutable, shared: building one per frame costs more

    def step(self, detections: Detections, dt: float) -> TrackFrame:
        return self._EMPTY

    def reset(self) -> None:
        return None
