"""Drawing one synthetic camera frame with OpenCV.

The background is the ground plane ``z = 0`` as a checkerboard of ``tile`` m squares that
fades into haze with distance, under a sky gradient above the horizon — computed per pixel
from the camera's rays (:func:`ground_background`). People are articulated figures
(:mod:`.figure`) whose joints are projected with :func:`simnet.sensing.camera.to_camera` and
:func:`~simnet.sensing.camera.project`, drawn far to near (painter's algorithm): the limbs on
the far side, the torso (the top's front colour when the person faces the camera, its back
colour otherwise), the near limbs, then the head (a face, or hair seen from behind).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from simnet.platform import Pose
from simnet.sensing.camera import NEAR_PLANE, Intrinsics, project, rotation, to_camera
from simnet.vision import deps
from simnet.vision.render.figure import ARM_WIDTH, HEAD_RADIUS, LEG_WIDTH, J, figure_joints
from simnet.vision.render.palette import Palette

_SHIFT = 4  # sub-pixel bits of OpenCV drawing calls
_SCALE = 1 << _SHIFT


@dataclass(frozen=True)
class GroundStyle:
    """Colours (BGR) and tile size of the background."""

    tile: float = 2.0
    light: tuple[int, int, int] = (150, 168, 160)
    dark: tuple[int, int, int] = (120, 138, 130)
    haze: tuple[int, int, int] = (190, 196, 196)
    haze_distance: float = 80.0
    sky_top: tuple[int, int, int] = (225, 190, 150)
    sky_horizon: tuple[int, int, int] = (235, 225, 215)


@dataclass(frozen=True)
class People:
    """The people to draw (a world state, or rows of a run's tables).

    Attributes
    ----------
    ids : (n,) int64; xy : (n, 2) m; heading : (n,) rad; height, width : (n,) m;
    phase : (n,) rad walk phase, or None (standing).
    """

    ids: np.ndarray
    xy: np.ndarray
    heading: np.ndarray
    height: np.ndarray
    width: np.ndarray
    phase: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.ids)


def ground_background(
    pose: Pose, intr: Intrinsics, style: GroundStyle = GroundStyle()
) -> np.ndarray:
    """The empty scene seen from ``pose``: ``(H, W, 3) uint8`` BGR (float32 arithmetic)."""
    f32 = np.float32
    dx = ((np.arange(intr.width, dtype=f32) + 0.5 - intr.cx) / intr.focal)[None, :]
    dy = ((np.arange(intr.height, dtype=f32) + 0.5 - intr.cy) / intr.focal)[:, None]
    r = rotation(pose).astype(f32)  # rows: camera axes in world coordinates
    # world ray of pixel (v, u): dx * right + dy * down + forward
    rx, ry, rz = (dx * r[0, i] + dy * r[1, i] + r[2, i] for i in range(3))
    norm = np.sqrt(rx * rx + ry * ry + rz * rz)
    cx, cy, cz = (f32(v) for v in pose.position)
    ground = (rz < -1e-6) & (cz > 0)
    t = np.where(ground, -cz / np.where(ground, rz, f32(-1.0)), f32(0.0))
    tile = f32(style.tile)
    ix = np.floor((cx + t * rx) / tile).astype(np.int64)
    iy = np.floor((cy + t * ry) / tile).astype(np.int64)
    light_tile = ((ix + iy) & 1) == 0
    fade = np.clip(t * norm / f32(style.haze_distance), 0.0, 1.0) ** f32(0.7)
    elev = np.clip(rz / norm, 0.0, 1.0)
    img = np.empty((intr.height, intr.width, 3), np.uint8)
    for c in range(3):
        base = np.where(light_tile, f32(style.light[c]), f32(style.dark[c]))
        ground_c = base + (f32(style.haze[c]) - base) * fade
        sky_c = f32(style.sky_horizon[c]) + f32(style.sky_top[c] - style.sky_horizon[c]) * elev
        value = np.where(ground, ground_c, sky_c)
        img[..., c] = np.clip(value + f32(0.5), 0, 255).astype(np.uint8)
    return img


def _pt(p: np.ndarray) -> tuple[int, int]:
    return (round(p[0] * _SCALE), round(p[1] * _SCALE))


def _limb(img: np.ndarray, pts: list[np.ndarray], color: np.ndarray, thickness: int) -> None:
    cv2 = deps.cv2()
    c = tuple(int(v) for v in color)
    for a, b in itertools.pairwise(pts):
        cv2.line(img, _pt(a), _pt(b), c, thickness, cv2.LINE_AA, _SHIFT)


def _draw_person(
    img: np.ndarray,
    uv: np.ndarray,
    px_per_m: float,
    height: float,
    width: float,
    colors: np.ndarray,
    faces_camera: bool,
    right_is_near: bool,
) -> None:
    """One figure from its projected joints ``uv (14, 2)``."""
    cv2 = deps.cv2()
    top = colors[0] if faces_camera else colors[1]
    legs, hair, skin = colors[2], colors[3], colors[4]
    arm_t = max(1, round(ARM_WIDTH * width * px_per_m))
    leg_t = max(1, round(LEG_WIDTH * width * px_per_m))
    near, far = ("r", "l") if right_is_near else ("l", "r")

    def leg(side: str) -> None:
        _limb(
            img, [uv[J[f"{side}_hip"]], uv[J[f"{side}_knee"]], uv[J[f"{side}_foot"]]], legs, leg_t
        )

    def arm(side: str) -> None:
        pts = [uv[J[f"{side}_shoulder"]], uv[J[f"{side}_elbow"]], uv[J[f"{side}_hand"]]]
        _limb(img, pts[:2], top, arm_t)
        _limb(img, pts[1:], skin, max(1, arm_t - 1))

    arm(far)
    leg(far)
    torso = np.array([uv[J["r_shoulder"]], uv[J["l_shoulder"]], uv[J["l_hip"]], uv[J["r_hip"]]])
    pts = np.rint(torso * _SCALE).astype(np.int32)
    cv2.fillConvexPoly(img, pts, tuple(int(v) for v in top), cv2.LINE_AA, _SHIFT)
    cv2.polylines(img, [pts], True, tuple(int(v) for v in top), arm_t, cv2.LINE_AA, _SHIFT)
    leg(near)
    arm(near)
    _limb(img, [uv[J["neck"]], uv[J["head"]]], skin, max(1, arm_t))
    radius = max(1, round(HEAD_RADIUS * height * px_per_m * _SCALE))
    centre = _pt(uv[J["head"]])
    if faces_camera:
        cv2.circle(img, centre, radius, tuple(int(v) for v in skin), -1, cv2.LINE_AA, _SHIFT)
        axes = (radius, radius)
        cv2.ellipse(
            img, centre, axes, 0, 180, 360, tuple(int(v) for v in hair), -1, cv2.LINE_AA, _SHIFT
        )
    else:
        cv2.circle(img, centre, radius, tuple(int(v) for v in hair), -1, cv2.LINE_AA, _SHIFT)


def render_view(
    people: People,
    pose: Pose,
    intr: Intrinsics,
    palette: Palette,
    background: np.ndarray | None = None,
) -> np.ndarray:
    """The frame a camera at ``pose`` takes of ``people``.

    Parameters
    ----------
    people : People
    pose : Pose
        Camera pose.
    intr : Intrinsics
        Camera intrinsics (the image is ``intr.width`` x ``intr.height``).
    palette : Palette
        Clothing of each identity.
    background : ndarray, shape (H, W, 3), uint8, optional
        Drawn on a copy of this (default: :func:`ground_background`).

    Returns
    -------
    ndarray, shape (intr.height, intr.width, 3), uint8
        BGR image.
    """
    img = ground_background(pose, intr) if background is None else background.copy()
    if img.shape[:2] != (intr.height, intr.width):
        raise ValueError(f"background is {img.shape[:2]}, camera is {(intr.height, intr.width)}")
    if len(people) == 0:
        return img
    joints = figure_joints(people.xy, people.heading, people.height, people.width, people.phase)
    cam = to_camera(joints, pose)  # (n, 14, 3)
    depth = cam[..., 2]
    ok = depth.min(axis=1) >= NEAR_PLANE
    uv = project(cam, intr)
    to_person = people.xy - pose.position[:2]
    forward = np.stack([np.cos(people.heading), np.sin(people.heading)], axis=1)
    faces = (forward * to_person).sum(axis=1) < 0  # walking towards the camera
    right_near = depth[:, J["r_shoulder"]] < depth[:, J["l_shoulder"]]
    order = np.argsort(-depth.mean(axis=1), kind="stable")
    for i in order:
        if not ok[i]:
            continue
        px_per_m = intr.focal / float(depth[i].mean())
        _draw_person(
            img, uv[i], px_per_m, float(people.height[i]), float(people.width[i]),
            palette.clothing(int(people.ids[i])), bool(faces[i]), bool(right_near[i]),
        )  # fmt: skip
    return img
