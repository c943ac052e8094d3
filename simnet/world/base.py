"""The world interface: ground truth at any simulated time."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WorldState:
    """Ground truth of every person present at time ``t``.

    Attributes
    ----------
    t : float
        Simulated time, s.
    ids : ndarray, shape (m,), int64
        Person ids (>= 1), globally unique over the run.
    xy : ndarray, shape (m, 2), float64
        Feet position on the ground plane, m.
    velocity : ndarray, shape (m, 2), float64
        Ground-plane velocity, m/s.
    heading : ndarray, shape (m,), float64
        Facing direction, rad, counter-clockwise from +x.
    height : ndarray, shape (m,), float64
        Body height, m.
    width : ndarray, shape (m,), float64
        Body (shoulder) width, m.
    """

    t: float
    ids: np.ndarray
    xy: np.ndarray
    velocity: np.ndarray
    heading: np.ndarray
    height: np.ndarray
    width: np.ndarray

    def __len__(self) -> int:
        return len(self.ids)

    @classmethod
    def empty(cls, t: float) -> WorldState:
        z = np.zeros(0)
        return cls(t, np.zeros(0, np.int64), np.zeros((0, 2)), np.zeros((0, 2)), z, z, z)


class World(ABC):
    """Ground truth as a function of time.

    ``state(t)`` must be called with non-decreasing ``t``; implementations that
    integrate motion step on a fixed internal time grid, so the answer for a given
    ``t`` does not depend on how often or by how many cameras it is asked.
    """

    @abstractmethod
    def state(self, t: float) -> WorldState:
        """Every person present at time ``t`` (s)."""

    def bounds(self) -> tuple[float, float, float, float] | None:
        """``(xmin, ymin, xmax, ymax)`` of the ground region in m, for plots; None if unknown."""
        return None
