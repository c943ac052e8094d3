"""The sensor interface: one camera frame in, detections (and hidden truth) out."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from simnet.platform import Pose
from simnet.world.base import WorldState
from trackers.types import Detections


@dataclass(frozen=True)
class Observation:
    """One camera frame.

    Attributes
    ----------
    detections : Detections
        What the tracker is given (no truth).
    det_person : ndarray, shape (n,), int64
        Person id behind each detection, -1 for clutter (engine log only).
    truth_ids : ndarray, shape (m,), int64
        People in view this frame (ground truth for evaluation).
    truth_boxes : ndarray, shape (m, 4), float64
        Their boxes, ``left, top, width, height`` px (clipped to the image).
    truth_visibility : ndarray, shape (m,), float64
        Visible fraction in [0, 1].
    truth_xy : ndarray, shape (m, 2), float64
        Ground-plane positions, m (NaN where unknown, e.g. image-only datasets).
    """

    detections: Detections
    det_person: np.ndarray
    truth_ids: np.ndarray
    truth_boxes: np.ndarray
    truth_visibility: np.ndarray
    truth_xy: np.ndarray


class Sensor(ABC):
    """A camera with its detector, keypoint and appearance models.

    Attributes
    ----------
    sensor_id : str
    fps : float
        Frames per second; frame k (1-based) is taken at ``(k - 1) / fps + offset`` s.
    offset : float
        Time of the first frame, s.
    n_frames : int or None
        Number of frames available (dataset replay), None if unbounded.
    """

    sensor_id: str
    fps: float
    offset: float = 0.0
    n_frames: int | None = None

    @abstractmethod
    def observe(self, frame: int, t: float, pose: Pose, world: WorldState) -> Observation:
        """Take frame ``frame`` (1-based) at time ``t`` from ``pose``, seeing ``world``."""
