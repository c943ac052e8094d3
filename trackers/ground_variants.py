"""Registration of the ground-frame variants of the registered trackers."""

from __future__ import annotations

from trackers.ground_appearance import GroundAppearanceTracker
from trackers.ground_rbpf import GroundRBPFTracker
from trackers.ground_sort import GroundSortTracker
from trackers.registry import register_ground_tracker

register_ground_tracker("sort")(GroundSortTracker)
register_ground_tracker("appearance")(GroundAppearanceTracker)
register_ground_tracker("rbpf")(GroundRBPFTracker)
