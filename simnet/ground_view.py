"""The camera view a node hands its tracker each frame: estimated pose, its error, intrinsics."""

from __future__ import annotations

import numpy as np

from simnet.fusion.positions import pack_states
from simnet.platform import Platform
from simnet.sensing.camera import Intrinsics
from trackers.ground_camera import CameraView
from trackers.ground_projection import back_project, back_project_jacobian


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


def pose_covariance(xy: np.ndarray, view: CameraView) -> np.ndarray:
    """Covariance ``(k, 2, 2)`` m² that the *absolute* pose error adds to ground points
    ``xy (k, 2)`` (the slow bias a single camera does not see, but another camera does).

    First order through the back-projection Jacobian at each point's pixel; for points
    behind the camera, the isotropic ``σ_x² + (r σ_yaw)²`` at horizontal range ``r``.
    """
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    sig2 = np.asarray(view.pose_sigma_abs, dtype=np.float64) ** 2
    uv = view.project_ground(xy)
    _, J = back_project_jacobian(uv, view)
    Jp = J[:, :, 2:8]
    cov = np.einsum("nik,k,njk->nij", Jp, sig2, Jp)
    bad = ~np.isfinite(cov).all(axis=(1, 2))
    if bad.any():
        r = np.hypot(xy[bad, 0] - view.position[0], xy[bad, 1] - view.position[1])
        cov[bad] = (sig2[0] + r**2 * sig2[3])[:, None, None] * np.eye(2)
    return cov


def shared_states(x: np.ndarray, P: np.ndarray, view: CameraView) -> np.ndarray:
    """Wire rows ``(k, 7)`` of ground states ``x (k, 4)``, ``P (k, 4, 4)`` with the absolute
    pose error added to the position covariance."""
    P = P.copy()
    P[:, :2, :2] += pose_covariance(x[:, :2], view)
    return pack_states(x, P)
