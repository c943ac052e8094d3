"""Hand-built scenes for ground-plane tracker tests: people as cylinders, a pinhole camera."""

from __future__ import annotations

import numpy as np

from simnet.platform import Pose
from simnet.sensing.camera import Intrinsics, project_people
from trackers.ground_camera import CameraView
from trackers.types import Detections

INTR = Intrinsics.from_fov(960, 720, np.radians(80))


def view_of(pose: Pose, t: float = 0.0) -> CameraView:
    """The exact view of a camera at ``pose``."""
    i = INTR
    return CameraView(
        pose.position,
        pose.yaw,
        pose.pitch,
        pose.roll,
        i.focal,
        i.cx,
        i.cy,
        i.width,
        i.height,
        time=t,
    )


def detections_of(
    xy: np.ndarray, pose: Pose, features: np.ndarray | None = None
) -> tuple[Detections, np.ndarray]:
    """Exact boxes of people at ``xy (n, 2)`` m seen from ``pose``, and the people's rows."""
    n = len(xy)
    proj = project_people(xy, np.full(n, 1.75), np.full(n, 0.5), pose, INTR)
    b = proj.boxes
    inside = (b[:, 0] > 1) & (b[:, 1] > 1) & (b[:, 0] + b[:, 2] < 959) & (b[:, 1] + b[:, 3] < 719)
    idx = proj.index[inside]
    feats = None if features is None else features[idx]
    return Detections(b[inside], np.ones(len(idx)), feats), idx
