"""Pinhole camera: intrinsics from resolution and field of view, extrinsics from a pose.

Conventions
-----------
World frame: ground plane ``z = 0``, ``z`` up, metres. Camera frame: ``x`` right, ``y`` down,
``z`` along the optical axis (forward), metres. Image: ``u`` right, ``v`` down, pixels, the
principal point at the image centre, square pixels.

The pose's ``yaw`` is the optical axis heading (rad, counter-clockwise from world ``+x``),
``pitch`` its elevation (rad, negative looks down), ``roll`` a rotation about the optical axis
(rad, positive turns the image content counter-clockwise, i.e. the camera clockwise as seen
from behind it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from simnet.platform import Pose

#: Points closer than this to the camera plane (m) count as behind the camera.
NEAR_PLANE = 0.1


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics.

    Attributes
    ----------
    width, height : int
        Image size, px.
    focal : float
        Focal length, px (``fx = fy``).
    cx, cy : float
        Principal point, px.
    """

    width: int
    height: int
    focal: float
    cx: float
    cy: float

    @classmethod
    def from_fov(cls, width: int, height: int, hfov: float) -> Intrinsics:
        """Intrinsics of a ``width`` x ``height`` px image with horizontal FOV ``hfov`` rad."""
        if not 0.0 < hfov < np.pi:
            raise ValueError(f"hfov must be in (0, pi) rad, got {hfov}")
        focal = 0.5 * width / np.tan(0.5 * hfov)
        return cls(int(width), int(height), float(focal), 0.5 * width, 0.5 * height)


def rotation(pose: Pose) -> np.ndarray:
    """World-to-camera rotation of ``pose``.

    Returns
    -------
    ndarray, shape (3, 3)
        Rows are the camera's right, down and forward axes in world coordinates, so
        ``p_cam = R @ (p_world - position)``.
    """
    cy, sy = math.cos(pose.yaw), math.sin(pose.yaw)
    cp, sp = math.cos(pose.pitch), math.sin(pose.pitch)
    cr, sr = math.cos(pose.roll), math.sin(pose.roll)
    # unrolled: right0 = (sy, -cy, 0); down0 = forward x right0 = (sp cy, sp sy, -cp)
    right0 = (sy, -cy, 0.0)
    down0 = (sp * cy, sp * sy, -cp)
    right = [cr * a + sr * b for a, b in zip(right0, down0, strict=True)]
    down = [-sr * a + cr * b for a, b in zip(right0, down0, strict=True)]
    return np.array([right, down, [cp * cy, cp * sy, sp]])


def to_camera(points: np.ndarray, pose: Pose, rot: np.ndarray | None = None) -> np.ndarray:
    """World points ``(..., 3)`` m to camera coordinates ``(..., 3)`` m.

    ``rot`` is :func:`rotation` of ``pose`` when the caller already has it.
    """
    r = rotation(pose) if rot is None else rot
    return (np.asarray(points, dtype=np.float64) - pose.position) @ r.T


def project(points_cam: np.ndarray, intr: Intrinsics) -> np.ndarray:
    """Camera-frame points ``(..., 3)`` to pixels ``(..., 2)``; NaN where ``z < NEAR_PLANE``."""
    z = points_cam[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(z >= NEAR_PLANE, 1.0 / z, np.nan)
    out = np.empty((*points_cam.shape[:-1], 2))
    out[..., 0] = intr.cx + intr.focal * points_cam[..., 0] * inv
    out[..., 1] = intr.cy + intr.focal * points_cam[..., 1] * inv
    return out


def cylinder_outline(
    xy: np.ndarray, height: np.ndarray, width: np.ndarray, cam_xy: np.ndarray
) -> np.ndarray:
    """Eight world points bounding each person's cylinder as seen from ``cam_xy``.

    For each person the points are the feet and head circles' extremes across (left/right) and
    along (near/far) the ground direction from the camera: their projections bound the
    cylinder's silhouette for any camera pitch.

    Parameters
    ----------
    xy : ndarray, shape (n, 2)
        Feet positions, m.
    height, width : ndarray, shape (n,)
        Cylinder height and diameter, m.
    cam_xy : ndarray, shape (2,)
        Camera ground position, m.

    Returns
    -------
    ndarray, shape (n, 8, 3)
        World points, m.
    """
    d = xy - cam_xy
    dist = np.hypot(d[:, 0], d[:, 1])
    safe = dist > 1e-9
    g = np.where(safe[:, None], d / np.where(safe, dist, 1.0)[:, None], [1.0, 0.0])
    perp = np.stack([g[:, 1], -g[:, 0]], axis=1)
    r = 0.5 * width[:, None]
    offs = np.stack([perp, -perp, g, -g], axis=1) * r[:, :, None]  # (n, 4, 2)
    ring = xy[:, None, :] + offs
    pts = np.empty((len(xy), 8, 3))
    pts[:, :4, :2] = ring
    pts[:, 4:, :2] = ring
    pts[:, :4, 2] = 0.0
    pts[:, 4:, 2] = height[:, None]
    return pts


@dataclass(frozen=True)
class Projection:
    """People projected into one image.

    Attributes
    ----------
    index : ndarray, shape (k,), int64
        Rows of the input arrays that are in front of the camera and overlap the image.
    boxes : ndarray, shape (k, 4)
        Unclipped boxes ``left, top, width, height`` px.
    depth : ndarray, shape (k,)
        Distance along the optical axis of the feet-head midpoint, m.
    """

    index: np.ndarray
    boxes: np.ndarray
    depth: np.ndarray


def project_people(
    xy: np.ndarray,
    height: np.ndarray,
    width: np.ndarray,
    pose: Pose,
    intr: Intrinsics,
    rot: np.ndarray | None = None,
) -> Projection:
    """Project people (cylinders) into the image of a camera at ``pose``.

    People with any outline point closer than :data:`NEAR_PLANE` to the camera plane (behind
    the camera or straddling it) are dropped, as are boxes that do not overlap the image.

    Parameters
    ----------
    xy : ndarray, shape (n, 2)
        Feet positions, m.
    height, width : ndarray, shape (n,)
        Body height and width, m.
    pose : Pose
        Camera pose.
    intr : Intrinsics
        Camera intrinsics.
    rot : ndarray, shape (3, 3), optional
        :func:`rotation` of ``pose``, if already computed.

    Returns
    -------
    Projection
    """
    n = len(xy)
    if n == 0:
        return Projection(np.zeros(0, np.int64), np.zeros((0, 4)), np.zeros(0))
    pts = to_camera(cylinder_outline(xy, height, width, pose.position[:2]), pose, rot)
    front = pts[:, :, 2].min(axis=1) >= NEAR_PLANE
    idx = np.flatnonzero(front)
    uv = project(pts[idx], intr)
    lo = uv.min(axis=1)
    hi = uv.max(axis=1)
    inside = (hi[:, 0] > 0) & (lo[:, 0] < intr.width) & (hi[:, 1] > 0) & (lo[:, 1] < intr.height)
    idx, lo, hi = idx[inside], lo[inside], hi[inside]
    depth = pts[idx, :, 2].mean(axis=1)
    boxes = np.concatenate([lo, hi - lo], axis=1)
    return Projection(idx.astype(np.int64), boxes, depth)


def clamp(x: np.ndarray, lo: float | np.ndarray, hi: float | np.ndarray) -> np.ndarray:
    """``min(max(x, lo), hi)`` elementwise (``np.clip`` without its per-call overhead)."""
    return np.minimum(np.maximum(x, lo), hi)


def clip_boxes(boxes: np.ndarray, width: int, height: int) -> np.ndarray:
    """Clip ltwh boxes ``(n, 4)`` px to the image ``[0, width] x [0, height]``."""
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    hi = np.array([width, height], dtype=np.float64)
    lo = clamp(b[:, :2], 0.0, hi)
    up = clamp(b[:, :2] + b[:, 2:], 0.0, hi)
    out = np.empty_like(b)
    out[:, :2] = lo
    out[:, 2:] = up - lo
    return out
