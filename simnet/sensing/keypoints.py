"""Synthetic torso keypoints (right/left shoulder, right/left hip) with confidences.

Body frame
----------
A person of height ``H`` and width ``W`` (m) has shoulders at height ``SHOULDER_Z · H`` and
``±SHOULDER_HALF · W`` along their right axis, hips at ``HIP_Z · H`` and ``±HIP_HALF · W``.
The right axis is the heading rotated by -90°. In a box (weak perspective) the right axis
shows as ``cos(rel)`` of its length along image ``x``, where ``rel`` is the person's heading
relative to the camera (heading minus bearing from camera to person): ``rel = 0`` is a back
view (right shoulder on the image right, S2T > 0), ``rel = π`` a front view (S2T < 0),
``±π/2`` side views (S2T near 0). See DESIGN.md §1 for the S2T ratio.

Confidences start at ``base_conf``, scale with the visible fraction, fall with
``|sin(rel)|`` (side views), more on the side turned away from the camera (self-occlusion by
the torso), jitter, and drop to zero (missing keypoint, coordinates 0) below
``min_conf`` or at random with ``p_missing``. Pixel noise has a standard deviation of
``pixel_noise`` box heights, growing as the confidence falls.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simnet.platform import Pose
from simnet.sensing.camera import Intrinsics, clamp, project, to_camera

SHOULDER_Z = 0.82
HIP_Z = 0.52
SHOULDER_HALF = 0.40
HIP_HALF = 0.25
#: Keypoint order (Rs, Ls, Rh, Lh): side (+1 right, -1 left) and body height fraction.
_SIDE = np.array([1.0, -1.0, 1.0, -1.0])
_HALF = np.array([SHOULDER_HALF, SHOULDER_HALF, HIP_HALF, HIP_HALF])
_ZFRAC = np.array([SHOULDER_Z, SHOULDER_Z, HIP_Z, HIP_Z])


@dataclass(frozen=True)
class KeypointParams:
    """Keypoint noise and confidence parameters (see the module docstring).

    Attributes
    ----------
    base_conf : float
        Confidence of a fully visible keypoint in a back/front view.
    side_drop_near, side_drop_far : float
        Fractional confidence loss at a pure side view for the keypoint on the side facing
        the camera and the one turned away.
    conf_jitter : float
        Std of the multiplicative confidence noise.
    min_conf : float
        Confidences below this are reported as missing (0).
    p_missing : float
        Probability that a keypoint is missing regardless of its confidence.
    pixel_noise : float
        Position noise std as a fraction of the box height, at confidence 1.
    """

    base_conf: float = 0.9
    side_drop_near: float = 0.2
    side_drop_far: float = 0.7
    conf_jitter: float = 0.05
    min_conf: float = 0.05
    p_missing: float = 0.02
    pixel_noise: float = 0.01


def keypoint_confidence(
    rel_heading: np.ndarray,
    visibility: np.ndarray,
    rng: np.random.Generator,
    params: KeypointParams = KeypointParams(),
) -> np.ndarray:
    """Per-keypoint confidences ``(n, 4)`` in ``[0, 1]``, 0 for missing keypoints."""
    rel = np.asarray(rel_heading, dtype=np.float64).reshape(-1)
    vis = clamp(np.asarray(visibility, dtype=np.float64).reshape(-1), 0.0, 1.0)
    s = np.sin(rel)[:, None]
    # right keypoints are turned away from the camera when sin(rel) > 0
    side = s * _SIDE[None, :]
    away = np.maximum(side, 0.0)  # |sin| <= 1, so no upper clamp is needed
    toward = np.maximum(-side, 0.0)
    conf = params.base_conf * vis[:, None]
    conf = conf * (1.0 - params.side_drop_far * away - params.side_drop_near * toward)
    if params.conf_jitter > 0:
        conf = conf * (1.0 + params.conf_jitter * rng.standard_normal(conf.shape))
    conf = clamp(conf, 0.0, 1.0)
    missing = conf < params.min_conf
    if params.p_missing > 0:
        missing |= rng.random(conf.shape) < params.p_missing
    return np.where(missing, 0.0, conf)


def _finish(
    xy: np.ndarray, conf: np.ndarray, box_h: np.ndarray, rng: np.random.Generator, p: KeypointParams
) -> np.ndarray:
    if p.pixel_noise > 0:
        std = p.pixel_noise * box_h[:, None] * (2.0 - np.maximum(conf, 0.0))
        xy = xy + rng.standard_normal(xy.shape) * std[:, :, None]
    out = np.concatenate([xy, conf[:, :, None]], axis=2)
    out[conf <= 0, :2] = 0.0
    return out


def synth_keypoints(
    boxes: np.ndarray,
    rel_heading: np.ndarray,
    visibility: np.ndarray,
    rng: np.random.Generator,
    params: KeypointParams = KeypointParams(),
) -> np.ndarray:
    """Keypoints of people in boxes, by weak perspective of the body frame.

    Parameters
    ----------
    boxes : ndarray, shape (n, 4)
        ``left, top, width, height`` px; the box width is taken as the body width.
    rel_heading : ndarray, shape (n,)
        Heading relative to the camera, rad (0 = facing away, π = facing the camera).
    visibility : ndarray, shape (n,)
        Visible fraction in [0, 1].
    rng : numpy.random.Generator
        Noise stream.
    params : KeypointParams
        Noise and confidence parameters.

    Returns
    -------
    ndarray, shape (n, 4, 3)
        (Rs, Ls, Rh, Lh) x (x px, y px, confidence).
    """
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    rel = np.asarray(rel_heading, dtype=np.float64).reshape(-1)
    cx = b[:, 0] + 0.5 * b[:, 2]
    dx = np.cos(rel)[:, None] * (_SIDE * _HALF)[None, :] * b[:, 2:3]
    x = cx[:, None] + dx
    y = b[:, 1:2] + (1.0 - _ZFRAC)[None, :] * b[:, 3:4]
    conf = keypoint_confidence(rel, visibility, rng, params)
    return _finish(np.stack([x, y], axis=2), conf, b[:, 3], rng, params)


def body_points(
    xy: np.ndarray, heading: np.ndarray, height: np.ndarray, width: np.ndarray
) -> np.ndarray:
    """World positions ``(n, 4, 3)`` m of the (Rs, Ls, Rh, Lh) keypoints of each person.

    Parameters
    ----------
    xy : ndarray, shape (n, 2)
        Feet positions, m.
    heading : ndarray, shape (n,)
        Facing direction, rad CCW from +x.
    height, width : ndarray, shape (n,)
        Body height and width, m.
    """
    right = np.stack([np.sin(heading), -np.cos(heading)], axis=1)  # heading rotated by -90°
    lateral = (_SIDE * _HALF)[None, :, None] * width[:, None, None] * right[:, None, :]
    pts = np.empty((len(xy), 4, 3))
    pts[:, :, :2] = xy[:, None, :] + lateral
    pts[:, :, 2] = _ZFRAC[None, :] * height[:, None]
    return pts


def projected_keypoints(
    xy: np.ndarray,
    heading: np.ndarray,
    height: np.ndarray,
    width: np.ndarray,
    rel_heading: np.ndarray,
    visibility: np.ndarray,
    box_height: np.ndarray,
    pose: Pose,
    intr: Intrinsics,
    rng: np.random.Generator,
    params: KeypointParams = KeypointParams(),
    rot: np.ndarray | None = None,
) -> np.ndarray:
    """Keypoints by full pinhole projection of the 3-D body frame (synthetic worlds).

    Parameters
    ----------
    xy, heading, height, width : ndarray
        Person state, shapes (n, 2), (n,), (n,), (n,) (m, rad).
    rel_heading, visibility, box_height : ndarray, shape (n,)
        Heading relative to the camera (rad), visible fraction, box height (px).
    pose, intr
        The camera.
    rng, params
        Noise stream and parameters.
    rot : ndarray, shape (3, 3), optional
        The camera rotation (:func:`simnet.sensing.camera.rotation`), if already computed.

    Returns
    -------
    ndarray, shape (n, 4, 3)
        (Rs, Ls, Rh, Lh) x (x px, y px, confidence).
    """
    uv = project(to_camera(body_points(xy, heading, height, width), pose, rot), intr)
    conf = keypoint_confidence(rel_heading, visibility, rng, params)
    bad = ~np.isfinite(uv).all(axis=2)
    conf = np.where(bad, 0.0, conf)
    return _finish(np.nan_to_num(uv), conf, np.asarray(box_height, np.float64), rng, params)
