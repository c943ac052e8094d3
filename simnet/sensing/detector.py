"""A pedestrian detector model: misses, box noise, clutter and scores.

- Detection probability of a person: ``p_detect · ramp(visibility) · ramp(box height)``, each
  ramp rising linearly from 0 at ``min_visibility`` (``min_height`` px) to 1 at
  ``full_visibility`` (``full_height`` px). Below the lower ends a person is never detected.
- Box noise: centre offsets with std ``box_noise`` times the box width (x) and height (y),
  log-normal size factors with std ``box_noise``; boxes are clipped to the image.
- Clutter: a Poisson number of false boxes per frame with mean ``clutter_rate``, heights
  log-normal around ``clutter_height`` (fraction of the image height), pedestrian aspect
  ratios, placed uniformly inside the image.
- Scores: ``sigmoid(N(score_true, score_std))`` for true detections (shifted down by
  ``score_visibility`` for partly hidden people) and ``sigmoid(N(score_clutter, score_std))``
  for clutter, so the two overlap as real detector confidences do.
- Frame drops: with probability ``p_frame_drop`` a whole frame yields no detections.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simnet.sensing.camera import clamp, clip_boxes

ASPECT = 0.41  # typical pedestrian box width / height


@dataclass(frozen=True)
class DetectorParams:
    """Detector parameters (see the module docstring); sizes in px, rates per frame."""

    p_detect: float = 0.9
    min_visibility: float = 0.1
    full_visibility: float = 0.5
    min_height: float = 10.0
    full_height: float = 30.0
    box_noise: float = 0.05
    clutter_rate: float = 0.2
    clutter_height: float = 0.3
    clutter_height_spread: float = 0.5
    score_true: float = 2.5
    score_clutter: float = 0.0
    score_std: float = 1.0
    score_visibility: float = 1.5
    p_frame_drop: float = 0.0


def _ramp(x: np.ndarray, lo: float, hi: float) -> np.ndarray:
    if hi <= lo:
        return (x >= lo).astype(np.float64)
    return clamp((x - lo) / (hi - lo), 0.0, 1.0)


def detection_probability(
    visibility: np.ndarray, box_height: np.ndarray, p: DetectorParams
) -> np.ndarray:
    """Probability ``(n,)`` that each person is detected, from visibility and box height px."""
    vis = np.asarray(visibility, dtype=np.float64)
    h = np.asarray(box_height, dtype=np.float64)
    prob = p.p_detect * _ramp(vis, p.min_visibility, p.full_visibility)
    prob = prob * _ramp(h, p.min_height, p.full_height)
    prob[vis < p.min_visibility] = 0.0
    prob[h < p.min_height] = 0.0
    return prob


def _sigmoid(x: np.ndarray) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-x))


def noisy_boxes(
    boxes: np.ndarray, p: DetectorParams, image_size: tuple[int, int], rng: np.random.Generator
) -> np.ndarray:
    """Boxes ``(n, 4)`` ltwh px with detector noise, clipped to the image."""
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    if p.box_noise > 0 and len(b):
        e = rng.standard_normal((len(b), 4)) * p.box_noise
        w = b[:, 2] * np.exp(e[:, 2])
        h = b[:, 3] * np.exp(e[:, 3])
        cx = b[:, 0] + 0.5 * b[:, 2] + e[:, 0] * b[:, 2]
        cy = b[:, 1] + 0.5 * b[:, 3] + e[:, 1] * b[:, 3]
        b = np.stack([cx - 0.5 * w, cy - 0.5 * h, w, h], axis=1)
    return clip_boxes(b, *image_size)


def clutter_boxes(
    p: DetectorParams, image_size: tuple[int, int], rng: np.random.Generator
) -> np.ndarray:
    """A Poisson number of false boxes ``(k, 4)`` ltwh px inside the image."""
    width, height = image_size
    k = int(rng.poisson(p.clutter_rate)) if p.clutter_rate > 0 else 0
    if k == 0:
        return np.zeros((0, 4))
    h = p.clutter_height * height * np.exp(p.clutter_height_spread * rng.standard_normal(k))
    h = clamp(h, max(p.min_height, 1.0), height)
    w = np.minimum(h * ASPECT * np.exp(0.15 * rng.standard_normal(k)), width)
    left = rng.random(k) * (width - w)
    top = rng.random(k) * (height - h)
    return np.stack([left, top, w, h], axis=1)


@dataclass(frozen=True)
class DetectorOutput:
    """One frame of detector output.

    Attributes
    ----------
    boxes : ndarray, shape (n, 4)
        ltwh px, true detections first, then clutter (callers shuffle).
    scores : ndarray, shape (n,)
    source : ndarray, shape (n,), int64
        Row of the input person for true detections, -1 for clutter.
    """

    boxes: np.ndarray
    scores: np.ndarray
    source: np.ndarray


def run_detector(
    boxes: np.ndarray,
    visibility: np.ndarray,
    p: DetectorParams,
    image_size: tuple[int, int],
    rng: np.random.Generator,
) -> DetectorOutput:
    """Detect the people in ``boxes`` (clipped truth boxes ``(m, 4)`` px) and add clutter.

    Parameters
    ----------
    boxes : ndarray, shape (m, 4)
        True boxes, ltwh px, clipped to the image.
    visibility : ndarray, shape (m,)
        Visible fraction of each person.
    p : DetectorParams
    image_size : (width, height) px
    rng : numpy.random.Generator

    Returns
    -------
    DetectorOutput
    """
    if p.p_frame_drop > 0 and rng.random() < p.p_frame_drop:
        return DetectorOutput(np.zeros((0, 4)), np.zeros(0), np.zeros(0, np.int64))
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    vis = np.asarray(visibility, dtype=np.float64).reshape(-1)
    hit = rng.random(len(b)) < detection_probability(vis, b[:, 3], p)
    src = np.flatnonzero(hit)
    det = noisy_boxes(b[src], p, image_size, rng)
    clutter = clutter_boxes(p, image_size, rng)
    mu = np.concatenate(
        [
            p.score_true - p.score_visibility * (1.0 - vis[src]),
            np.full(len(clutter), p.score_clutter),
        ]
    )
    scores = _sigmoid(mu + p.score_std * rng.standard_normal(len(mu)))
    source = np.concatenate([src, np.full(len(clutter), -1)]).astype(np.int64)
    return DetectorOutput(np.concatenate([det, clutter]), scores, source)
