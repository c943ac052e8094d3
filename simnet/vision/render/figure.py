"""Articulated figures: the 3-D joints of walking people (world coordinates, metres).

A person at feet position ``(x, y)`` with facing direction ``heading`` (rad, CCW from +x),
height ``H`` and width ``W`` (the cylinder of :mod:`simnet.sensing.camera`) gets 14 joints.
Shoulders and hips sit exactly where :mod:`simnet.sensing.keypoints` puts the synthetic
keypoints (``SHOULDER_Z · H``, ``±SHOULDER_HALF · W`` along the person's right axis, and so
on), so a rendered figure and the synthetic keypoint model agree. The head's top is at
``H`` and the feet at ground level. Walking swings the legs in the sagittal plane by
``±LEG_SWING`` (rad) with the walk ``phase`` (rad), and the arms the opposite way.
"""

from __future__ import annotations

import numpy as np

from simnet.sensing.keypoints import HIP_HALF, HIP_Z, SHOULDER_HALF, SHOULDER_Z

JOINTS: tuple[str, ...] = (
    "head", "neck", "r_shoulder", "l_shoulder", "r_elbow", "l_elbow", "r_hand", "l_hand",
    "r_hip", "l_hip", "r_knee", "l_knee", "r_foot", "l_foot",
)  # fmt: skip
J = {name: i for i, name in enumerate(JOINTS)}

HEAD_RADIUS = 0.065  # fraction of H
NECK_Z = 0.87
KNEE_Z = 0.28
UPPER_ARM = 0.19  # fraction of H
FOREARM = 0.17
ARM_OUT = 0.40  # elbow/hand lateral offset, fraction of W (arm edge at the cylinder)
FOOT_IN = 0.2  # foot lateral offset, fraction of W
LEG_SWING = np.radians(15.0)  # feet stay within the 0.5 W cylinder radius
ARM_SWING = np.radians(15.0)
KNEE_BEND = np.radians(12.0)

#: Limb widths as fractions of the body width W (drawn line thickness).
ARM_WIDTH = 0.2
LEG_WIDTH = 0.3


def body_axes(heading: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Forward and right unit vectors ``(n, 3)`` of people facing ``heading`` (rad)."""
    h = np.asarray(heading, dtype=np.float64).reshape(-1)
    zero = np.zeros_like(h)
    forward = np.stack([np.cos(h), np.sin(h), zero], axis=1)
    right = np.stack([np.sin(h), -np.cos(h), zero], axis=1)  # heading rotated by -90°
    return forward, right


def _swing(base: np.ndarray, length: np.ndarray, angle: np.ndarray, fwd: np.ndarray) -> np.ndarray:
    """``base`` plus a segment of ``length`` hanging down, swung forward by ``angle``."""
    down = np.array([0.0, 0.0, -1.0])
    direction = np.sin(angle)[:, None] * fwd + np.cos(angle)[:, None] * down
    return base + length[:, None] * direction


def figure_joints(
    xy: np.ndarray,
    heading: np.ndarray,
    height: np.ndarray,
    width: np.ndarray,
    phase: np.ndarray | None = None,
) -> np.ndarray:
    """World positions of every joint of every person.

    Parameters
    ----------
    xy : ndarray, shape (n, 2)
        Feet positions, m.
    heading : ndarray, shape (n,)
        Facing direction, rad.
    height, width : ndarray, shape (n,)
        Body height and width, m.
    phase : ndarray, shape (n,), optional
        Walk phase, rad (None: standing still, limbs vertical).

    Returns
    -------
    ndarray, shape (n, 14, 3)
        Joints in the order of :data:`JOINTS`, m.
    """
    xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
    n = len(xy)
    H = np.asarray(height, dtype=np.float64).reshape(n)
    W = np.asarray(width, dtype=np.float64).reshape(n)
    fwd, right = body_axes(heading)
    swing = np.zeros(n) if phase is None else np.sin(np.asarray(phase, np.float64).reshape(n))
    feet = np.concatenate([xy, np.zeros((n, 1))], axis=1)
    up = np.array([0.0, 0.0, 1.0])

    def at(z: float, lateral: np.ndarray) -> np.ndarray:
        return feet + (z * H)[:, None] * up + lateral[:, None] * right

    out = np.empty((n, len(JOINTS), 3))
    out[:, J["head"]] = at(1.0 - HEAD_RADIUS, np.zeros(n))
    out[:, J["neck"]] = at(NECK_Z, np.zeros(n))
    for side, sign in (("r", 1.0), ("l", -1.0)):
        out[:, J[f"{side}_shoulder"]] = at(SHOULDER_Z, sign * SHOULDER_HALF * W)
        out[:, J[f"{side}_hip"]] = at(HIP_Z, sign * HIP_HALF * W)
        leg = sign * LEG_SWING * swing
        arm = -sign * ARM_SWING * swing
        shoulder_out = at(SHOULDER_Z, sign * ARM_OUT * W)
        elbow = _swing(shoulder_out, UPPER_ARM * H, arm, fwd)
        out[:, J[f"{side}_elbow"]] = elbow
        out[:, J[f"{side}_hand"]] = _swing(elbow, FOREARM * H, arm + 0.5 * np.abs(arm), fwd)
        hip = out[:, J[f"{side}_hip"]]
        knee = _swing(hip, (HIP_Z - KNEE_Z) * H, leg, fwd)
        out[:, J[f"{side}_knee"]] = knee
        foot = _swing(knee, KNEE_Z * H, leg - KNEE_BEND * np.clip(-swing * sign, 0, 1), fwd)
        foot += (sign * (FOOT_IN - HIP_HALF) * W)[:, None] * right
        out[:, J[f"{side}_foot"]] = foot
    return out


def walk_phase(distance: np.ndarray, height: np.ndarray) -> np.ndarray:
    """Walk phase (rad) after walking ``distance`` m: one stride (two steps) per 0.8·H m."""
    return 2.0 * np.pi * np.asarray(distance) / (0.8 * np.asarray(height))
