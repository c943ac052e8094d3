"""Platform mobility models (where a platform is at time t)."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Literal

import numpy as np

from simnet.configbase import Section


class FixedMobilityConfig(Section):
    """A platform that does not move (its pose is the platform's ``pose``)."""

    kind: Literal["fixed"] = "fixed"


MobilityConfig = FixedMobilityConfig


class Mobility(ABC):
    """Position and direction of travel of a platform as a function of time."""

    @abstractmethod
    def position(self, t: float) -> np.ndarray:
        """``(3,)`` position at ``t`` s, m."""

    def heading(self, t: float) -> float | None:
        """Direction of travel, rad, or None when not moving."""
        return None


class FixedMobility(Mobility):
    """Stays at ``origin``."""

    def __init__(self, origin: np.ndarray) -> None:
        self.origin = np.asarray(origin, dtype=np.float64)

    def position(self, t: float) -> np.ndarray:
        return self.origin


def build_mobility(cfg: MobilityConfig, origin: np.ndarray, rng: np.random.Generator) -> Mobility:
    """Build the mobility model of one platform; ``origin`` is the configured pose position."""
    return FixedMobility(origin)
