"""The camera view a node hands its tracker each frame: estimated pose, its error, intrinsics."""

from __future__ import annotations

import numpy as np

from simnet.platform import Platform
from simnet.sensing.camera import Intrinsics
from trackers.ground_camera import CameraView
from trackers.ground_projection import back_project


class ViewSource:
    """Builds :class:`~trackers.ground_camera.CameraView` objects of one node's camera.

    Parameters
    ----------
    platform : Platform
        Gives the estimated pose and its error model.
    intr : Intrinsics
        The camera's intrinsics (assumed known exactly).
    frame_dt : float
        Seconds between frames (the interval the frame-to-frame pose error is taken over).
    """

    def __init__(self, platform: Platform, intr: Intrinsics, frame_dt: float) -> None:
        self.platform = platform
        self.intr = intr
        self.sigma_rel = platform.pose_sigmas(frame_dt)
        self.sigma_abs = platform.pose_sigmas()

    def view(self, t: float) -> CameraView:
        """The view at camera time ``t`` s."""
        p = self.platform.estimated_pose(t)
        i = self.intr
        return CameraView(
            p.position,
            p.yaw,
            p.pitch,
            p.roll,
            i.focal,
            i.cx,
            i.cy,
            i.width,
            i.height,
            self.sigma_rel,
            self.sigma_abs,
            t,
        )


def boxes_on_ground(boxes: np.ndarray, view: CameraView) -> np.ndarray:
    """Ground positions ``(n, 2)`` m of image boxes' foot points (NaN where not measurable);
    how an image-frame tracker's output is placed on the ground for evaluation."""
    return back_project(boxes, view).xy
