"""What a ground-plane tracker knows of its camera: the estimated pose and the intrinsics.

Conventions (the simulator's): world frame with the ground plane ``z = 0``, ``z`` up, metres;
camera frame ``x`` right, ``y`` down, ``z`` forward; image ``u`` right, ``v`` down, pixels.
``yaw`` is the optical axis heading (rad, counter-clockwise from world ``+x``), ``pitch`` its
elevation (rad, negative looks down), ``roll`` a rotation about the optical axis (rad).
This module is pure numpy: a tracker gets a :class:`CameraView` per frame from whoever runs
it (the simulator's node, or a dataset's calibration).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Generic, TypeVar

import numpy as np


def camera_rotation(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """World-to-camera rotation ``(3, 3)``: rows are the camera's right, down and forward axes
    in world coordinates, so ``p_cam = R @ (p_world - position)``."""
    cy, sy = math.cos(yaw), math.sin(yaw)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cr, sr = math.cos(roll), math.sin(roll)
    right0 = (sy, -cy, 0.0)  # the camera's axes before the roll
    down0 = (sp * cy, sp * sy, -cp)
    return np.array(
        [_mix(cr, right0, sr, down0), _mix(-sr, right0, cr, down0), [cp * cy, cp * sy, sp]]
    )


def _mix(a: float, p: tuple[float, ...], b: float, q: tuple[float, ...]) -> list[float]:
    """``a p + b q`` of two 3-vectors, element by element (Python floats: a tiny per-view
    computation that numpy's per-call overhead would dominate)."""
    return [a * p[0] + b * q[0], a * p[1] + b * q[1], a * p[2] + b * q[2]]


_T = TypeVar("_T")


class _once(Generic[_T]):
    """A per-instance cached property without :func:`functools.cached_property`'s lock
    (Python 3.11 takes one per first access): a view's derived matrices are computed once
    per frame, and that overhead was a noticeable part of a ground tracker's step."""

    def __init__(self, func: Callable[[Any], _T]) -> None:
        self.func, self.name = func, func.__name__
        self.__doc__ = func.__doc__

    def __get__(self, obj: Any, owner: type | None = None) -> _T:
        if obj is None:
            return self  # type: ignore[return-value]
        value = self.func(obj)
        obj.__dict__[self.name] = value  # shadows this (non-data) descriptor from now on
        return value


@dataclass(frozen=True)
class CameraView:
    """A camera's estimated pose and intrinsics at one frame.

    Attributes
    ----------
    position : ndarray, shape (3,)
        Estimated camera position, m.
    yaw, pitch, roll : float
        Estimated attitude, rad.
    focal, cx, cy : float
        Intrinsics, px (square pixels).
    width, height : int
        Image size, px.
    pose_sigma : ndarray, shape (6,)
        Std of the pose estimate's frame-to-frame error: ``x, y, z`` (m), ``yaw, pitch,
        roll`` (rad); what a single-camera tracker must allow for.
    pose_sigma_abs : ndarray, shape (6,)
        Std of the absolute pose error (slow bias included); what positions shared with
        other platforms are uncertain by.
    time : float
        Camera time of the frame, s.
    """

    position: np.ndarray
    yaw: float
    pitch: float
    roll: float
    focal: float
    cx: float
    cy: float
    width: int
    height: int
    pose_sigma: np.ndarray = field(default_factory=lambda: np.zeros(6))
    pose_sigma_abs: np.ndarray = field(default_factory=lambda: np.zeros(6))
    time: float = 0.0

    @_once
    def rotation(self) -> np.ndarray:
        """World-to-camera rotation ``(3, 3)`` (computed once)."""
        return camera_rotation(self.yaw, self.pitch, self.roll)

    @_once
    def _rotation_derivative_rows(self) -> np.ndarray:
        """``d R / d(yaw, pitch, roll)`` ``(3, 3, 3)`` in closed form (computed once)."""
        cy, sy = math.cos(self.yaw), math.sin(self.yaw)
        cp, sp = math.cos(self.pitch), math.sin(self.pitch)
        cr, sr = math.cos(self.roll), math.sin(self.roll)
        right0 = (sy, -cy, 0.0)
        down0 = (sp * cy, sp * sy, -cp)
        zero = (0.0, 0.0, 0.0)
        # derivatives of (right0, down0, forward) by yaw and by pitch
        d_yaw = ((cy, sy, 0.0), (-sp * sy, sp * cy, 0.0), [-cp * sy, cp * cy, 0.0])
        d_pitch = (zero, (cp * cy, cp * sy, sp), [-sp * cy, -sp * sy, cp])
        dR = [
            [_mix(cr, dr0, sr, dd0), _mix(-sr, dr0, cr, dd0), dfw]
            for dr0, dd0, dfw in (d_yaw, d_pitch)
        ]
        dR.append([_mix(-sr, right0, cr, down0), _mix(-cr, right0, -sr, down0), list(zero)])
        return np.array(dR)

    @_once
    def rotation_derivatives(self) -> np.ndarray:
        """``d Rᵀ / d(yaw, pitch, roll)`` ``(3, 3, 3)`` in closed form (computed once)."""
        return np.ascontiguousarray(self._rotation_derivative_rows.transpose(0, 2, 1))

    @_once
    def rotation_derivative_matrix(self) -> np.ndarray:
        """:attr:`rotation_derivatives` side by side as ``(3, 9)``: columns ``3 i .. 3 i + 2``
        are ``(d Rᵀ / d angle_i)ᵀ``, so ``dc @ M`` gives every angle's ray derivative at once.

        Stored in Fortran order, as the transposes it is made of: BLAS takes a different
        (transposed-operand) kernel for it, and that kernel's rounding is the one the three
        separate products ``dc @ (d Rᵀ / d angle_i)ᵀ`` had."""
        return np.asfortranarray(self._rotation_derivative_rows.transpose(1, 0, 2).reshape(3, 9))

    @_once
    def pixel_ray_derivatives(self) -> np.ndarray:
        """``d(Rᵀ d_cam) / d(u, v)`` ``(3, 2)``, 1/px: the world ray's change per pixel."""
        return (self.rotation[:2] / self.focal).T

    @_once
    def pose_variance(self) -> np.ndarray:
        """``pose_sigma²`` ``(6,)``."""
        return np.asarray(self.pose_sigma, dtype=np.float64) ** 2

    @_once
    def vertical_vanishing_point(self) -> np.ndarray:
        """Homogeneous pixel ``(3,)`` of the world's downward vertical direction."""
        return self.intrinsic_matrix @ self.rotation @ np.array([0.0, 0.0, -1.0])

    @_once
    def intrinsic_matrix(self) -> np.ndarray:
        """``K`` ``(3, 3)``."""
        return np.array([[self.focal, 0.0, self.cx], [0.0, self.focal, self.cy], [0.0, 0.0, 1.0]])

    @_once
    def ground_to_image(self) -> np.ndarray:
        """Homography ``G`` ``(3, 3)``: ground points ``(x, y, 1)`` to homogeneous pixels."""
        R = self.rotation
        c = np.asarray(self.position, dtype=np.float64)
        M = np.stack([R[:, 0], R[:, 1], -R @ c], axis=1)
        return self.intrinsic_matrix @ M

    def depth(self, xy: np.ndarray) -> np.ndarray:
        """Distance ``(n,)`` m along the optical axis of ground points ``xy (n, 2)``."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        fwd = self.rotation[2]
        d = np.column_stack([xy - self.position[:2], np.full(len(xy), -self.position[2])])
        return d @ fwd

    def project_ground(self, xy: np.ndarray) -> np.ndarray:
        """Pixels ``(n, 2)`` of ground points ``xy (n, 2)`` m; NaN behind the camera."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        h = np.column_stack([xy, np.ones(len(xy))]) @ self.ground_to_image.T
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = h[:, :2] / h[:, 2:3]
        uv[h[:, 2] <= 0] = np.nan
        return uv


def project_ground_jacobian(view: CameraView, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pixels of ground points and the Jacobian of the projection.

    Parameters
    ----------
    view : CameraView
    xy : ndarray, shape (n, 2)
        Ground points, m.

    Returns
    -------
    uv : ndarray, shape (n, 2)
        Pixels (NaN behind the camera).
    J : ndarray, shape (n, 2, 2)
        ``d(u, v) / d(x, y)``, px/m (NaN behind the camera).
    """
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    with np.errstate(divide="ignore", invalid="ignore"):
        return _project_ground_jacobian(view, xy)


def _project_ground_jacobian(view: CameraView, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`project_ground_jacobian` of float points ``xy (n, 2)``; the caller silences
    numpy's divide warnings."""
    G = view.ground_to_image
    hom = np.ones((len(xy), 3))
    hom[:, :2] = xy
    h = hom @ G.T
    uv = h[:, :2] / h[:, 2:3]
    # d(h_i / h_2)/dx_k = (G_ik - uv_i G_2k) / h_2, as (n, 4) rows (i, k) = 00, 01, 10, 11
    J = ((G[:2, :2].reshape(4) - uv[:, _I_OF_IK] * G[2, _K_OF_IK]) / h[:, 2:3]).reshape(-1, 2, 2)
    behind = h[:, 2] <= 0
    if behind.any():
        uv[behind] = np.nan
        J[behind] = np.nan
    return uv, J


_I_OF_IK = np.array([0, 0, 1, 1])  # row i and column k of the flattened 2 x 2 Jacobian
_K_OF_IK = np.array([0, 1, 0, 1])


def image_motion_homography(prev: CameraView, cur: CameraView) -> np.ndarray:
    """Homography ``(3, 3)`` carrying ground-plane pixels of ``prev`` into ``cur``.

    A point on the ground seen at pixel ``p`` in the previous frame is seen at ``H p`` in the
    current one; it is exact for the feet of people standing still and the usual
    camera-motion compensation for everything else.
    """
    H = cur.ground_to_image @ np.linalg.inv(prev.ground_to_image)
    return H / H[2, 2]


def apply_homography(H: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """Pixels ``(n, 2)`` mapped by ``H (3, 3)``."""
    uv = np.asarray(uv, dtype=np.float64).reshape(-1, 2)
    h = np.column_stack([uv, np.ones(len(uv))]) @ H.T
    with np.errstate(divide="ignore", invalid="ignore"):
        return h[:, :2] / h[:, 2:3]


class ViewAware:
    """Mixin of trackers that use the camera's estimated pose; the runner calls
    :meth:`set_view` before every ``step``."""

    view: CameraView | None = None
    prev_view: CameraView | None = None

    @property
    def needs_view(self) -> bool:
        """Whether this instance uses the views (trackers with an off switch override)."""
        return True

    def set_view(self, view: CameraView) -> None:
        """The camera view of the frame about to be stepped (the previous one is kept)."""
        self.prev_view, self.view = self.view, view

    def clear_views(self) -> None:
        """Forget both views (tracker reset)."""
        self.prev_view = self.view = None
