"""Which way recorded people face, from their motion.

The heading relative to the camera, ``rel`` (rad; 0 = walking away, the camera sees the back;
``π`` = walking toward the camera), is ``atan2(-right, away)`` where ``right`` and ``away``
are the person's motion components along the image-right and away-from-camera directions on
the ground. Two estimates:

- **ground plane** (world coordinates known and consistent with the image): a homography
  from image feet points to the ground is fitted to the ground truth; its Jacobian maps the
  image-up direction at the feet to the bearing away from the camera on the ground, and the
  ground velocity is split along that bearing and its perpendicular
  (:func:`ground_components`);
- **image plane** (otherwise): ``right = du / h`` (box centre motion in body heights) and
  ``away = -f · dh / h²`` (a pinhole camera sees depth ``Z = f · H / h``, so
  ``dZ / H = -f · dh / h²``), with ``f`` the focal length in pixels.

Rates are differences over ``±half_window`` frames within a track (clipped at its ends).
Where the motion is below ``min_speed`` the last (else next) valid estimate of the same track
is carried over; tracks that never move get NaN.
"""

from __future__ import annotations

import numpy as np

from simnet.datasets.tables import BoxTable


def _track_order(ids: np.ndarray, frame: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Order by (id, frame) and each sorted row's track start and end (exclusive)."""
    order = np.lexsort((frame, ids))
    sid = ids[order]
    change = np.flatnonzero(np.diff(sid)) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(sid)]])
    track = np.repeat(np.arange(len(starts)), ends - starts)
    return order, starts[track], ends[track]


def track_rates(
    ids: np.ndarray, frame: np.ndarray, values: np.ndarray, half_window: int
) -> np.ndarray:
    """Per-frame rate of change of ``values`` along each track.

    Parameters
    ----------
    ids, frame : ndarray, shape (n,)
        Track id and frame of each row (any order).
    values : ndarray, shape (n, k)
        Quantities to differentiate.
    half_window : int
        The rate at a row is the difference between the rows ``half_window`` before and after
        it in the same track (fewer at the ends) divided by their frame distance.

    Returns
    -------
    ndarray, shape (n, k)
        Rates per frame, 0 for single-row tracks, in the input row order.
    """
    n = len(ids)
    values = np.asarray(values, dtype=np.float64).reshape(n, -1)
    out = np.zeros_like(values)
    if n == 0:
        return out
    order, start, end = _track_order(np.asarray(ids), np.asarray(frame))
    pos = np.arange(n)
    lo = np.maximum(pos - half_window, start)
    hi = np.minimum(pos + half_window, end - 1)
    f = np.asarray(frame, dtype=np.float64)[order]
    v = values[order]
    span = f[hi] - f[lo]
    rate = np.zeros_like(v)
    np.divide(v[hi] - v[lo], span[:, None], out=rate, where=span[:, None] > 0)
    out[order] = rate
    return out


def fill_along_tracks(ids: np.ndarray, frame: np.ndarray, values: np.ndarray) -> np.ndarray:
    """Replace NaN by the previous valid value of the same track, else the next one."""
    n = len(ids)
    out = np.asarray(values, dtype=np.float64).copy()
    if n == 0:
        return out
    order, start, end = _track_order(np.asarray(ids), np.asarray(frame))
    v = out[order]
    pos = np.arange(n)
    valid = np.isfinite(v)
    prev = np.maximum.accumulate(np.where(valid, pos, -1))
    prev_ok = prev >= start
    nxt = np.minimum.accumulate(np.where(valid, pos, n)[::-1])[::-1]
    next_ok = nxt < end
    src = np.where(prev_ok, prev, np.where(next_ok, nxt, -1))
    filled = np.where(src >= 0, v[np.maximum(src, 0)], np.nan)
    out[order] = filled
    return out


def feet_points(boxes: np.ndarray) -> np.ndarray:
    """Bottom-centre points ``(n, 2)`` px of ltwh boxes."""
    return np.stack([boxes[:, 0] + 0.5 * boxes[:, 2], boxes[:, 1] + boxes[:, 3]], axis=1)


def fit_homography(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """Least-squares homography ``(3, 3)`` mapping ``src`` (n, 2) to ``dst`` (n, 2), n >= 4.

    Normalised direct linear transform (Hartley): both point sets are shifted to zero mean and
    scaled to mean distance √2 before the SVD.
    """

    def norm(p: np.ndarray) -> np.ndarray:
        c = p.mean(axis=0)
        s = np.sqrt(2.0) / max(np.hypot(*(p - c).T).mean(), 1e-12)
        return np.array([[s, 0, -s * c[0]], [0, s, -s * c[1]], [0, 0, 1]])

    ts, td = norm(src), norm(dst)
    a = apply_homography(ts, src)
    b = apply_homography(td, dst)
    n = len(a)
    rows = np.zeros((2 * n, 9))
    rows[0::2, 0:2], rows[0::2, 2] = a, 1
    rows[0::2, 6:8] = -b[:, :1] * a
    rows[0::2, 8] = -b[:, 0]
    rows[1::2, 3:5], rows[1::2, 5] = a, 1
    rows[1::2, 6:8] = -b[:, 1:2] * a
    rows[1::2, 8] = -b[:, 1]
    h = np.linalg.svd(rows, full_matrices=False)[2][-1].reshape(3, 3)
    h = np.linalg.inv(td) @ h @ ts
    return h / h[2, 2]


def apply_homography(h: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Map points ``(n, 2)`` through homography ``h`` ``(3, 3)``."""
    p = np.asarray(pts, dtype=np.float64)
    q = p @ h[:, :2].T + h[:, 2]
    return q[:, :2] / q[:, 2:3]


def homography_jacobian(h: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Jacobians ``(n, 2, 2)`` of the homography at ``pts`` (n, 2): d(out) / d(in)."""
    p = np.asarray(pts, dtype=np.float64)
    q = p @ h[:, :2].T + h[:, 2]
    w = q[:, 2]
    j = h[None, :2, :2] / w[:, None, None]
    j = j - (q[:, :2, None] / w[:, None, None] ** 2) * h[None, 2:3, :2]
    return j


def ground_components(
    h_img: np.ndarray, feet: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Ground velocities ``v`` (n, 2) split into image-right and away-from-camera parts.

    The ground image of the image-up direction at a feet point is the bearing away from the
    camera (vertical image lines meet at the camera's nadir when there is no roll); "right"
    is perpendicular to it, on the side the image-right direction lies (which also copes
    with mirrored world frames).
    """
    jac = homography_jacobian(h_img, feet)
    away = -jac[:, :, 1]
    away = away / np.maximum(np.hypot(away[:, 0], away[:, 1]), 1e-12)[:, None]
    img_right = jac[:, :, 0]
    cw = np.stack([away[:, 1], -away[:, 0]], axis=1)  # away turned clockwise
    side = np.sign((cw * img_right).sum(axis=1))
    right = cw * np.where(side == 0, 1.0, side)[:, None]
    return (v * right).sum(axis=1), (v * away).sum(axis=1)


def ground_homography(table: BoxTable, max_error: float = 0.1) -> np.ndarray | None:
    """Image-feet-to-ground homography from the rows with world positions, if consistent.

    Returns None when fewer than 8 rows have world positions or when the median reprojection
    error of the feet points exceeds ``max_error`` box heights (e.g. a moving camera whose
    world frame moves with it).
    """
    known = np.isfinite(table.xy).all(axis=1)
    if known.sum() < 8:
        return None
    feet = feet_points(table.boxes[known])
    xy = table.xy[known]
    try:
        h = fit_homography(feet, xy)
        back = apply_homography(np.linalg.inv(h), xy)
    except np.linalg.LinAlgError:
        return None
    err = np.hypot(*(back - feet).T) / np.maximum(table.boxes[known, 3], 1.0)
    return h if np.isfinite(err).all() and np.median(err) <= max_error else None


def relative_heading(
    table: BoxTable,
    focal: float,
    fps: float,
    half_window: int = 5,
    min_speed: float = 0.2,
    body_height: float = 1.7,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Heading relative to the camera and world heading of every row of a ground-truth table.

    Parameters
    ----------
    table : BoxTable
        Ground truth of one camera.
    focal : float
        Focal length, px (image-plane estimate only).
    fps : float
        Frame rate, 1/s.
    half_window : int
        Half window of the rate estimates, frames.
    min_speed : float
        Slower motion (m/s; image-plane speeds converted with ``body_height``) is too weak to
        tell the heading.
    body_height : float
        Assumed body height, m, for the image-plane speed test.

    Returns
    -------
    rel : ndarray, shape (n,)
        Heading relative to the camera, rad (NaN for people never seen moving).
    heading : ndarray, shape (n,)
        World heading, rad CCW from +x (NaN without consistent world coordinates).
    velocity : ndarray, shape (n, 2)
        World velocity, m/s (NaN without world coordinates).
    """
    n = len(table)
    ids, frame, boxes = table.ids, table.frame, table.boxes
    h_img = ground_homography(table)
    heading = np.full(n, np.nan)
    velocity = track_rates(ids, frame, table.xy, half_window) * fps
    if h_img is not None:
        v = velocity / fps
        right, away = ground_components(h_img, feet_points(boxes), v)
        speed = np.hypot(v[:, 0], v[:, 1]) * fps
        heading = np.where(speed >= min_speed, np.arctan2(v[:, 1], v[:, 0]), np.nan)
        heading = fill_along_tracks(ids, frame, heading)
    else:
        h = np.maximum(boxes[:, 3], 1.0)
        rates = track_rates(
            ids, frame, np.stack([boxes[:, 0] + 0.5 * boxes[:, 2], h], 1), half_window
        )
        right = rates[:, 0] / h
        away = -focal * rates[:, 1] / h**2
        speed = np.hypot(right, away) * body_height * fps
    rel = np.where(speed >= min_speed, np.arctan2(-right, away), np.nan)
    return fill_along_tracks(ids, frame, rel), heading, velocity
