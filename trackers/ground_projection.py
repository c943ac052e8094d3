"""Ground-plane measurements: box foot points back-projected through the estimated pose.

A detection's foot point (bottom centre of its box) defines a ray from the camera; where the
ray meets the flat ground ``z = 0`` is the person's position. Its covariance is propagated to
first order (the Jacobian of the back-projection) from

- the foot point's pixel noise, std ``sigma_u = foot_sigma_u · box width`` across and
  ``sigma_v = foot_sigma_v · box height`` along the image column, and
- the pose error (``CameraView.pose_sigma``: x, y, z in m, yaw, pitch, roll in rad),

so far-away people, whose rays graze the ground, are uncertain mostly along the ray. The
box bottom is the nearest point of a person's feet, not their centre: the point is pushed
``foot_offset`` m (about a body radius) further along the ray's ground direction. A box cut
by the image's left or right edge has its foot point's ``u`` std widened to half its width.
Rays
that point at or above the horizon (or meet the ground behind a grazing angle closer than
``min_depression`` to the horizon), points farther than ``max_range`` m from the camera's
ground position, and boxes cut by the image's bottom edge (their foot point is not the
feet) are dropped and counted.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from trackers.ground_camera import CameraView

_EYE2 = np.eye(2)
_EYE2.setflags(write=False)


@dataclass(frozen=True)
class GroundMeasurements:
    """Ground positions of one frame's detections.

    Attributes
    ----------
    xy : ndarray, shape (n, 2)
        Ground position, m (NaN where dropped).
    cov : ndarray, shape (n, 2, 2)
        Position covariance, m² (NaN where dropped).
    valid : ndarray, shape (n,), bool
    dropped : dict of str to int
        Counts of dropped detections by reason: ``no_ground`` (ray misses the ground),
        ``beyond_range``, ``truncated`` (box cut by the bottom edge).
    """

    xy: np.ndarray
    cov: np.ndarray
    valid: np.ndarray
    dropped: dict[str, int] = field(default_factory=dict)


def foot_points(boxes: np.ndarray, view: CameraView | None = None) -> np.ndarray:
    """Foot points ``(n, 2)`` px of ltwh boxes ``(n, 4)``.

    Without a view, the bottom centres. With one, the point of the bottom edge on the
    person's image axis: a standing person's axis is a world vertical, whose image passes
    through the vertical vanishing point, so on a camera looking down it leans, and the
    box's centre column (midway between feet and head) is not the feet's.
    """
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    uv = np.empty((len(b), 2))
    with np.errstate(divide="ignore", invalid="ignore"):
        uv[:, 0], uv[:, 1] = _foot_columns(b, view)
    return uv


def _foot_columns(b: np.ndarray, view: CameraView | None) -> tuple[np.ndarray, np.ndarray]:
    """Foot point columns ``u (n,)`` and rows ``v (n,)`` px of ltwh boxes ``b (n, 4)``
    (:func:`foot_points`; the caller silences numpy's divide warnings)."""
    centre = b[:, :2] + 0.5 * b[:, 2:]  # (n, 2): box centre column uc and row vm
    vb = b[:, 1] + b[:, 3]
    if view is None or len(b) == 0:
        return centre[:, 0], vb
    vp = view.vertical_vanishing_point
    # direction (du, dv) from the box centre towards the vanishing point
    duv = vp[:2] - vp[2] * centre
    dv = duv[:, 1]
    slope = np.where(np.abs(dv) > 1e-12, duv[:, 0] / dv, 0.0)
    return centre[:, 0] + (vb - centre[:, 1]) * slope, vb


def _camera_rays(u: np.ndarray, v: np.ndarray, view: CameraView) -> np.ndarray:
    """Camera-frame ray directions ``(n, 3)`` (``z`` component 1) of pixels ``u, v (n,)``."""
    dc = np.empty((len(u), 3))
    dc[:, 0] = (u - view.cx) / view.focal
    dc[:, 1] = (v - view.cy) / view.focal
    dc[:, 2] = 1.0
    return dc


def ray_ground(uv: np.ndarray, view: CameraView) -> tuple[np.ndarray, np.ndarray]:
    """World ray directions and their ground intersections.

    Parameters
    ----------
    uv : ndarray, shape (n, 2)
        Pixels.
    view : CameraView

    Returns
    -------
    d : ndarray, shape (n, 3)
        Ray directions in the world frame (camera-frame ``z`` component 1).
    xy : ndarray, shape (n, 2)
        Ground intersections, m (meaningless where ``d[:, 2] >= 0``).
    """
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return _ground_hits(_camera_rays(uv[:, 0], uv[:, 1], view), view)


def _ground_hits(dc: np.ndarray, view: CameraView) -> tuple[np.ndarray, np.ndarray]:
    """World directions ``(n, 3)`` of camera-frame rays ``dc (n, 3)`` and their ground
    intersections ``(n, 2)`` (:func:`ray_ground`; the caller silences divide warnings)."""
    d, xy, _ = _ground_hits_along(dc, view)
    return d, xy


def _ground_hits_along(
    dc: np.ndarray, view: CameraView
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_ground_hits` and the ray parameter ``λ (n,)`` of each hit (``-c_z / d_z``)."""
    d = dc @ view.rotation  # Rᵀ dc per row
    c = np.asarray(view.position, dtype=np.float64)
    lam = -c[2] / d[:, 2]
    return d, c[:2] + lam[:, None] * d[:, :2], lam


def back_project_jacobian(uv: np.ndarray, view: CameraView) -> tuple[np.ndarray, np.ndarray]:
    """Ground points and the Jacobian of the back-projection.

    Returns
    -------
    xy : ndarray, shape (n, 2)
        Ground points, m.
    J : ndarray, shape (n, 2, 8)
        ``d xy / d(u, v, x, y, z, yaw, pitch, roll)`` (m/px, m/m, m/rad).
    """
    _, xy, J = _back_project(uv, view)
    return xy, J


def _back_project(uv: np.ndarray, view: CameraView) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Ray directions ``(n, 3)``, ground points ``(n, 2)`` and Jacobians ``(n, 2, 8)``."""
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return _rays_jacobian(_camera_rays(uv[:, 0], uv[:, 1], view), view)


def _rays_jacobian(dc: np.ndarray, view: CameraView) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_back_project` from the camera-frame rays ``dc (n, 3)`` of the pixels (the
    caller silences numpy's divide warnings)."""
    n = len(dc)
    d, xy, lam = _ground_hits_along(dc, view)
    cz = float(view.position[2])
    dz = d[:, 2]
    # xy = c_xy - c_z d_xy / d_z: derivative with respect to the direction d
    dxy_dd = np.zeros((n, 2, 3))
    dxy_dd[:, 0, 0] = dxy_dd[:, 1, 1] = lam  # -c_z / d_z
    dxy_dd[:, :, 2] = cz * d[:, :2] / (dz**2)[:, None]
    dxy_dcz = -d[:, :2] / dz[:, None]
    dd = np.empty((n, 3, 5))
    dd[:, :, :2] = view.pixel_ray_derivatives
    # (dc @ dRt[i].T for the three angles i) as one product: [n, i, j] -> [n, j, i]
    dd[:, :, 2:] = (dc @ view.rotation_derivative_matrix).reshape(n, 3, 3).transpose(0, 2, 1)
    both = dxy_dd @ dd  # (n, 2, 5): u, v, yaw, pitch, roll
    J = np.empty((n, 2, 8))
    J[:, :, 0:2] = both[:, :, 0:2]
    J[:, :, 2:4] = _EYE2
    J[:, :, 4] = dxy_dcz
    J[:, :, 5:8] = both[:, :, 2:5]
    return d, xy, J


def back_project(
    boxes: np.ndarray,
    view: CameraView,
    foot_sigma_u: float = 0.05,
    foot_sigma_v: float = 0.06,
    max_range: float = 60.0,
    min_depression: float = 0.02,
    bottom_margin: float = 1.0,
    foot_offset: float = 0.0,
    lean: bool = False,
) -> GroundMeasurements:
    """Ground positions and covariances of detection foot points.

    Parameters
    ----------
    boxes : ndarray, shape (n, 4)
        ltwh boxes, px.
    view : CameraView
        Estimated pose (with its std) and intrinsics.
    foot_sigma_u, foot_sigma_v : float
        Foot-point pixel std as fractions of the box width and height.
    max_range : float
        Largest accepted horizontal distance from the camera, m.
    min_depression : float
        Smallest accepted angle of the ray below the horizon, rad.
    bottom_margin : float
        Boxes whose bottom is within this many px of the image's bottom edge are dropped.
    foot_offset : float
        Distance from the box's foot point to the person's centre along the ground, m.
    lean : bool
        Take the foot point on the person's leaning image axis (:func:`foot_points`)
        rather than the bottom centre.

    Returns
    -------
    GroundMeasurements
    """
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    with np.errstate(divide="ignore", invalid="ignore"):
        return _back_project_boxes(
            b, view, foot_sigma_u, foot_sigma_v, max_range, min_depression, bottom_margin,
            foot_offset, lean,
        )  # fmt: skip


def _back_project_boxes(
    b: np.ndarray,
    view: CameraView,
    foot_sigma_u: float,
    foot_sigma_v: float,
    max_range: float,
    min_depression: float,
    bottom_margin: float,
    foot_offset: float,
    lean: bool,
) -> GroundMeasurements:
    """:func:`back_project` of float boxes ``b (n, 4)``, numpy's divide warnings silenced."""
    n = len(b)
    u, v = _foot_columns(b, view if lean else None)
    d, xy, J = _rays_jacobian(_camera_rays(u, v, view), view)
    norm = np.sqrt(np.add.reduce(d * d, axis=1))  # np.linalg.norm(d, axis=1), lighter
    truncated = v >= view.height - bottom_margin
    below = -d[:, 2] > _sin(min_depression) * norm  # NaN rays: not below the horizon
    g = xy - np.asarray(view.position, dtype=np.float64)[:2]
    rng = np.hypot(g[:, 0], g[:, 1])
    ground = below & ~truncated  # meets the ground, not cut by the bottom edge
    valid = ground & (rng <= max_range)
    if foot_offset:
        xy = xy + foot_offset * g / rng[:, None]
    w = b[:, 2]
    side = (b[:, 0] <= bottom_margin) | (b[:, 0] + w >= view.width - bottom_margin)
    var = np.empty((n, 8))
    var[:, 0] = (foot_sigma_u * w) ** 2
    if side.any():
        var[side, 0] = (0.5 * w[side]) ** 2
    var[:, 1] = (foot_sigma_v * b[:, 3]) ** 2
    var[:, 2:] = view.pose_variance
    cov = np.einsum("nik,nk,njk->nij", J, var, J)
    n_valid = int(np.count_nonzero(valid))
    if n_valid < n:
        xy = np.where(valid[:, None], xy, np.nan)
        cov = np.where(valid[:, None, None], cov, np.nan)
    n_trunc, n_ground = int(np.count_nonzero(truncated)), int(np.count_nonzero(ground))
    dropped = {
        "no_ground": n - n_trunc - n_ground,
        "beyond_range": n_ground - n_valid,
        "truncated": n_trunc,
    }
    return GroundMeasurements(xy, cov, valid, dropped)


@lru_cache(maxsize=8)
def _sin(angle: float) -> float:
    """``sin(angle)`` as numpy computes it, cached (a per-call constant)."""
    return float(np.sin(angle))


def warp_boxes(boxes: np.ndarray, prev: CameraView, cur: CameraView) -> np.ndarray:
    """Camera-motion compensation of image boxes between two frames.

    Each box's foot point is carried by the ground-plane homography from ``prev`` to ``cur``
    (back-projected to the ground, projected again) and its size scaled by the ratio of the
    foot point's depths, so a person standing still keeps its box while the camera moves.
    Boxes whose foot point does not meet the ground in ``prev``, or lands behind ``cur``,
    are returned unchanged.

    Parameters
    ----------
    boxes : ndarray, shape (n, 4)
        ltwh boxes in ``prev``, px.
    prev, cur : CameraView

    Returns
    -------
    ndarray, shape (n, 4)
        ltwh boxes in ``cur``, px.
    """
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    if len(b) == 0:
        return b.copy()
    d, xy = ray_ground(foot_points(b), prev)
    z0 = prev.depth(xy)
    z1 = cur.depth(xy)
    uv = cur.project_ground(xy)
    ok = (d[:, 2] < 0) & (z0 > 0) & (z1 > 0) & np.isfinite(uv).all(axis=1)
    out = b.copy()
    k = z0[ok] / z1[ok]
    w, h = b[ok, 2] * k, b[ok, 3] * k
    out[ok, 0] = uv[ok, 0] - 0.5 * w
    out[ok, 1] = uv[ok, 1] - h
    out[ok, 2] = w
    out[ok, 3] = h
    return out
