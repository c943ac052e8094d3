"""Synthetic torso keypoints (right/left shoulder, right/left hip) with confidences.

Body frame
----------
A person of height ``H`` and width ``W`` (m) has shoulders at height ``SHOULDER_Z · H`` and
``±SHOULDER_HALF · W`` along their right axis, hips at ``HIP_Z · H`` and ``±HIP_HALF · W``.
The right axis is the heading rotated by -90°. In a box (weak perspective) the right axis
shows as ``cos(rel)`` of its length along image ``x``, where ``rel`` is the person's heading
relative to the camera (heading minus bearing from camera to person): ``rel = 0`` is a back
view (right shoulder on the image right, S2T > 0), ``rel = π`` a front view (S2T < 0),
``±π/2`` side views (S2T near 0). The S2T ratio is defined in docs/trackers.md.

Confidences start at ``base_conf``, scale with the visible fraction, fall with
``|sin(rel)|`` (side views), more on the side turned away from the camera (self-occlusion by
the torso), jitter, and drop to zero (missing keypoint, coordinates 0) below
``min_conf`` or at random with ``p_missing``. Pixel noise has a standard deviation of
``pixel_noise`` box heights, growing as the confidence falls.

Pose-estimator errors
---------------------
A real pose estimator (BlazePose on pedestrian crops) errs in ways the geometry above does
not: it confuses the person's left and right (mostly seen from behind: a back view read as
a front view, which flips the S2T sign), finds no pose at all on some crops, and places
shoulders and hips with an error that is a sizeable part of the torso width. Three terms,
all 0 by default (then no random numbers are drawn for them and the output is unchanged):

- ``flip_front`` / ``flip_back``: probability that right and left are swapped (all four
  keypoints, as one body) in a pure front / back view, interpolated linearly in
  ``cos(rel)`` between them;
- ``pose_dropout``: probability that no pose is found (all four confidences 0: S2T
  undefined);
- ``lateral_noise``: std of an extra horizontal error of each keypoint, in box heights;
- ``width_scale``: the estimator's apparent torso width relative to the body model's (the
  horizontal spread of the four keypoints about their mean is scaled by it; 1 = none).

They are fitted to BlazePose on real crops by :mod:`simnet.sensing.keypoints_fit`.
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
    flip_front, flip_back : float
        Probability of a left/right swap in a front / back view (pose-estimator error).
    pose_dropout : float
        Probability that no pose is found (all keypoints missing).
    lateral_noise : float
        Extra horizontal keypoint error std, fraction of the box height.
    width_scale : float
        Apparent torso width of the estimator relative to the body model (1 = the model's).
    hide_covered : bool
        Keypoints inside a nearer person's box are missing
        (:func:`simnet.sensing.occlusion_mix.hide_covered_keypoints`; applied by the sensors).
    """

    base_conf: float = 0.9
    side_drop_near: float = 0.2
    side_drop_far: float = 0.7
    conf_jitter: float = 0.05
    min_conf: float = 0.05
    p_missing: float = 0.02
    pixel_noise: float = 0.01
    flip_front: float = 0.0
    flip_back: float = 0.0
    pose_dropout: float = 0.0
    lateral_noise: float = 0.0
    width_scale: float = 1.0
    hide_covered: bool = False

    @property
    def estimator_errors(self) -> bool:
        """True when any pose-estimator error term is on."""
        terms = (self.flip_front, self.flip_back, self.pose_dropout, self.lateral_noise)
        return any(terms) or self.width_scale != 1.0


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


_SWAP = np.array([1, 0, 3, 2])  # (Rs, Ls, Rh, Lh) -> (Ls, Rs, Lh, Rh)


def flip_probability(rel_heading: np.ndarray, params: KeypointParams) -> np.ndarray:
    """Left/right swap probability ``(n,)`` at relative headings ``rel_heading`` (rad)."""
    back = 0.5 * (1.0 + np.cos(np.asarray(rel_heading, dtype=np.float64)))
    return params.flip_front + (params.flip_back - params.flip_front) * back


def estimator_errors(
    xy: np.ndarray,
    conf: np.ndarray,
    rel_heading: np.ndarray,
    box_h: np.ndarray,
    rng: np.random.Generator,
    p: KeypointParams,
) -> tuple[np.ndarray, np.ndarray]:
    """Apply the pose-estimator error terms to keypoints ``xy (n, 4, 2)``, ``conf (n, 4)``.

    Draws from ``rng`` only for the terms that are on (module docstring), in the order
    lateral noise, left/right swap, dropout (the width scale draws nothing).
    """
    n = len(conf)
    if p.width_scale != 1.0:
        xy = xy.copy()
        mid = xy[:, :, 0].mean(axis=1, keepdims=True)
        xy[:, :, 0] = mid + p.width_scale * (xy[:, :, 0] - mid)
    if p.lateral_noise > 0:
        xy = xy.copy()
        xy[:, :, 0] += p.lateral_noise * box_h[:, None] * rng.standard_normal((n, 4))
    if p.flip_front > 0 or p.flip_back > 0:
        swap = rng.random(n) < flip_probability(rel_heading, p)
        xy = np.where(swap[:, None, None], xy[:, _SWAP], xy)
        conf = np.where(swap[:, None], conf[:, _SWAP], conf)
    if p.pose_dropout > 0:
        conf = np.where((rng.random(n) < p.pose_dropout)[:, None], 0.0, conf)
    return xy, conf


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
    xy = np.stack([x, y], axis=2)
    if params.estimator_errors:
        xy, conf = estimator_errors(xy, conf, rel, b[:, 3], rng, params)
    return _finish(xy, conf, b[:, 3], rng, params)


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
    uv, box_h = np.nan_to_num(uv), np.asarray(box_height, np.float64).reshape(-1)
    if params.estimator_errors:
        rel = np.asarray(rel_heading, dtype=np.float64).reshape(-1)
        uv, conf = estimator_errors(uv, conf, rel, box_h, rng, params)
    return _finish(uv, conf, box_h, rng, params)
