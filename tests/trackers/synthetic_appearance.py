"""Synthetic re-ID features and keypoints for real detection files (test helper).

Each detection is linked to the ground-truth identity behind it (IoU >= 0.5, one-to-one per
frame, Hungarian on IoU); unlinked detections are clutter with random features, one random
vector per persistent false-positive object (:func:`link_clutter`) plus per-detection noise,
so a false positive recurring at one place looks the same in every frame. A person's
feature combines an identity vector, orientation *facets* (front, back, side) blended by
the facing direction, a slowly drifting nuisance term and white noise
(:func:`features_for_sequence`).

The facing direction is keyed to image-plane motion: walking down the image (towards the
camera) shows the front, walking up shows the back, horizontal walking shows a side. The
signed "facing-away" cosine ``c = -v_y / |v|`` also drives the keypoints, whose S2T ratio is
``s2t_scale · c`` plus noise, so its sign follows the walking direction (positive = walking
away). A person standing still keeps the last facing direction (side before any motion).

The simulator's appearance model (simnet/sensing) will replace this helper in the tests.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

from trackers.geometry import iou_matrix


def link_detections(gt: np.ndarray, det: np.ndarray, min_iou: float = 0.5) -> np.ndarray:
    """Ground-truth row behind each detection (-1 for clutter).

    Parameters
    ----------
    gt : ndarray, shape (m, >=6)
        MOTChallenge ground-truth rows ``frame, id, l, t, w, h, ...``.
    det : ndarray, shape (n, >=6)
        Detection rows in the same format.

    Returns
    -------
    ndarray, shape (n,), int64
        Index into ``gt`` rows, or -1.
    """
    link = np.full(len(det), -1, np.int64)
    for f in np.unique(det[:, 0]):
        di = np.flatnonzero(det[:, 0] == f)
        gi = np.flatnonzero(gt[:, 0] == f)
        if len(gi) == 0:
            continue
        iou = iou_matrix(det[di, 2:6], gt[gi, 2:6])
        r, c = linear_sum_assignment(-iou)
        ok = iou[r, c] >= min_iou
        link[di[r[ok]]] = gi[c[ok]]
    return link


def link_clutter(det: np.ndarray, link: np.ndarray, min_iou: float = 0.5, max_gap: int = 5):
    """Group clutter detections into persistent false-positive "objects".

    A clutter detection continues the clutter object of the most overlapping clutter
    detection (IoU >= ``min_iou``) of the previous ``max_gap`` frames, so a false positive
    that recurs at one place (a pole, a reflection) keeps one appearance.

    Parameters
    ----------
    det : ndarray, shape (n, >=6)
    link : ndarray, shape (n,)
        From :func:`link_detections`; rows with -1 are clutter.

    Returns
    -------
    ndarray, shape (n,), int64
        Clutter object index ``0 .. K-1`` for clutter rows, -1 for people.
    """
    obj = np.full(len(det), -1, np.int64)
    clutter = np.flatnonzero(link < 0)
    frames = det[clutter, 0]
    n_obj = 0
    for f in np.unique(frames):
        now = clutter[frames == f]
        recent = clutter[(frames < f) & (frames >= f - max_gap)]
        if len(recent):
            iou = iou_matrix(det[now, 2:6], det[recent, 2:6])
            r, c = linear_sum_assignment(-iou)
            ok = iou[r, c] >= min_iou
            obj[now[r[ok]]] = obj[recent[c[ok]]]
        fresh = now[obj[now] < 0]
        obj[fresh] = n_obj + np.arange(len(fresh))
        n_obj += len(fresh)
    return obj


def facing_cosine(gt: np.ndarray, half_window: int = 5, min_speed: float = 0.004) -> np.ndarray:
    """Signed facing-away cosine ``c ∈ [-1, 1]`` of each ground-truth row.

    Parameters
    ----------
    gt : ndarray, shape (m, >=6)
    half_window : int
        Frames either side used for the velocity (central difference).
    min_speed : float
        Speed (box heights per frame) below which the person counts as standing.

    Returns
    -------
    ndarray, shape (m,)
        ``-v_y / |v|`` from the box-centre velocity; held while standing, 0 before moving.
    """
    out = np.zeros(len(gt))
    for pid in np.unique(gt[:, 1]):
        rows = np.flatnonzero(gt[:, 1] == pid)
        rows = rows[np.argsort(gt[rows, 0])]
        f = gt[rows, 0]
        cx = gt[rows, 2] + gt[rows, 4] / 2
        cy = gt[rows, 3] + gt[rows, 5] / 2
        n = len(rows)
        lo = np.clip(np.arange(n) - half_window, 0, n - 1)
        hi = np.clip(np.arange(n) + half_window, 0, n - 1)
        span = np.maximum(f[hi] - f[lo], 1.0)
        vx, vy = (cx[hi] - cx[lo]) / span, (cy[hi] - cy[lo]) / span
        speed = np.hypot(vx, vy)
        moving = speed > min_speed * gt[rows, 5]
        c = np.where(moving, -vy / np.maximum(speed, 1e-12), np.nan)
        last = 0.0
        for k in range(n):  # hold the last facing direction while standing
            last = c[k] if moving[k] else last
            c[k] = last
        out[rows] = c
    return out


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def synthetic_keypoints(
    boxes: np.ndarray, s2t: np.ndarray, rng: np.random.Generator, jitter: float = 0.01
) -> np.ndarray:
    """Keypoints ``(n, 4, 3)`` inside ltwh ``boxes (n, 4)`` whose S2T ratio is about ``s2t``.

    Shoulders sit at 20 % and hips at 50 % of the box height; the torso length is 30 % of the
    height and the signed shoulder/hip x-offset is ``s2t`` times it. Pixel jitter has standard
    deviation ``jitter`` box heights; confidences are uniform in [0.5, 1]. Rows with NaN
    ``s2t`` get zero confidences (undefined orientation).
    """
    n = len(boxes)
    left, top, w, h = boxes.T
    cx = left + w / 2
    half = np.nan_to_num(s2t) * 0.3 * h / 2
    kp = np.zeros((n, 4, 3))
    kp[:, 0, 0], kp[:, 1, 0] = cx + half, cx - half  # right / left shoulder
    kp[:, 2, 0], kp[:, 3, 0] = cx + half, cx - half  # right / left hip
    kp[:, :2, 1] = (top + 0.2 * h)[:, None]
    kp[:, 2:, 1] = (top + 0.5 * h)[:, None]
    kp[:, :, :2] += rng.normal(0.0, 1.0, (n, 4, 2)) * (jitter * h)[:, None, None]
    kp[:, :, 2] = rng.uniform(0.5, 1.0, (n, 4))
    kp[np.isnan(s2t), :, 2] = 0.0
    return kp


def occluders(gt: np.ndarray, det: np.ndarray, link: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The other person covering most of each linked detection, and how much.

    Returns
    -------
    other : ndarray, shape (n,), int64
        Ground-truth row of the most covering other person, -1 if none.
    cover : ndarray, shape (n,)
        Fraction of the detection box's area covered by that person's box.
    """
    other = np.full(len(det), -1, np.int64)
    cover = np.zeros(len(det))
    for i in np.flatnonzero(link >= 0):
        rows = np.flatnonzero((gt[:, 0] == det[i, 0]) & (gt[:, 1] != gt[link[i], 1]))
        if len(rows) == 0:
            continue
        b, o = det[i, 2:6], gt[rows, 2:6]
        iw = np.clip(
            np.minimum(b[0] + b[2], o[:, 0] + o[:, 2]) - np.maximum(b[0], o[:, 0]), 0, None
        )
        ih = np.clip(
            np.minimum(b[1] + b[3], o[:, 1] + o[:, 3]) - np.maximum(b[1], o[:, 1]), 0, None
        )
        frac = iw * ih / max(b[2] * b[3], 1e-9)
        k = int(np.argmax(frac))
        if frac[k] > 0:
            other[i], cover[i] = rows[k], frac[k]
    return other, cover


def _identity_drift(
    gt: np.ndarray, dim: int, rho: float, rng: np.random.Generator
) -> dict[tuple[int, int], np.ndarray]:
    """Per-identity AR(1) appearance drift ``(D,)`` by ``(id, frame)``, unit per-dim variance."""
    out: dict[tuple[int, int], np.ndarray] = {}
    for pid in np.unique(gt[:, 1]).astype(np.int64):
        frames = gt[gt[:, 1] == pid, 0].astype(np.int64)
        first, last = int(frames.min()), int(frames.max())
        shocks = rng.normal(size=(last - first + 1, dim))
        state = shocks[0]
        for k in range(last - first + 1):
            if k:
                state = rho * state + np.sqrt(1.0 - rho * rho) * shocks[k]
            out[(int(pid), first + k)] = state
    return out


def features_for_sequence(
    gt: np.ndarray,
    det: np.ndarray,
    rng: np.random.Generator,
    dim: int = 128,
    spread: float = 0.3,
    facet_scale: float = 1.0,
    drift: float = 2.0,
    rho: float = 0.9,
    white: float = 0.5,
    occlusion: float = 1.0,
    s2t_scale: float = 0.8,
    s2t_noise: float = 0.1,
    undefined_rate: float = 0.05,
) -> tuple[np.ndarray, np.ndarray]:
    """Appearance features and keypoints for every detection row of a sequence.

    A person's feature is ``unit(g + spread·(e_i + facet_scale·Σ_f w_f φ_{i,f} +
    drift·n_i(t)) + white·ε)``: ``g`` the common "pedestrian" direction, ``e_i`` and the
    facets ``φ_{i,f}`` (front, back, side) unit random vectors per identity with the facet
    weights ``w`` from the facing direction, ``n_i(t)`` a per-identity AR(1) drift over
    frames (pose, light; correlation ``rho`` per frame) and ``ε`` white noise; the random
    terms have per-dimension standard deviation ``1/√D`` (norm about 1). A clutter object's
    feature is ``unit(g + spread·e_o + white·ε)``.

    Parameters
    ----------
    gt : ndarray, shape (m, >=6)
        Ground truth (MOTChallenge rows).
    det : ndarray, shape (n, >=6)
        Detections (MOTChallenge rows).
    rng : numpy.random.Generator
    dim : int
        Feature dimension ``D``.
    spread : float
        Scale of what tells people apart, relative to the common direction.
    facet_scale, drift : float
        Norms of the orientation facet and of the drift, relative to the identity vector.
    rho : float
        Frame-to-frame correlation of the drift.
    white : float
        Norm of the per-detection white noise.
    occlusion : float
        A detection whose box is covered to a fraction ``a`` by another person's box takes
        ``occlusion · a`` of its identity vector from that person (mixed features).
    s2t_scale, s2t_noise : float
        S2T ratio ``= s2t_scale · c + N(0, s2t_noise²)``.
    undefined_rate : float
        Fraction of detections whose keypoints have zero confidence.

    Returns
    -------
    features : ndarray, shape (n, D), float32
        Unit norm.
    keypoints : ndarray, shape (n, 4, 3)
    """
    n = len(det)
    link = link_detections(gt, det)
    person = link >= 0
    cos = facing_cosine(gt)
    ids = np.unique(gt[:, 1]).astype(np.int64)
    pos = {int(i): k for k, i in enumerate(ids)}
    common = _unit(rng.normal(size=dim))
    ident = _unit(rng.normal(size=(len(ids), dim)))
    facets = _unit(rng.normal(size=(len(ids), 3, dim)))  # front, back, side
    drift_of = _identity_drift(gt, dim, rho, rng)
    c = np.zeros(n)
    c[person] = cos[link[person]]
    weights = np.stack([np.clip(-c, 0, None), np.clip(c, 0, None), 1.0 - np.abs(c)], axis=1)
    weights /= np.linalg.norm(weights, axis=1, keepdims=True)
    pid = gt[link[person], 1].astype(np.int64)
    k = np.array([pos[int(i)] for i in pid], dtype=np.int64)
    frames = det[person, 0].astype(np.int64)
    wander = np.array([drift_of[(int(i), int(f))] for i, f in zip(pid, frames, strict=True)])
    wander = wander.reshape(-1, dim) / np.sqrt(dim)
    who = ident[k] + facet_scale * np.einsum("nf,nfd->nd", weights[person], facets[k])
    other, cover = occluders(gt, det, link)
    occ = other[person] >= 0
    alpha = (occlusion * cover[person])[occ, None]
    k_other = np.array([pos[int(i)] for i in gt[other[person][occ], 1]], dtype=np.int64)
    who[occ] = (1 - alpha) * who[occ] + alpha * ident[k_other]
    clutter = link_clutter(det, link)
    n_obj = int(clutter.max()) + 1 if (~person).any() else 0
    clutter_base = _unit(rng.normal(size=(n_obj, dim)))
    feats = np.zeros((n, dim))
    feats[person] = common + spread * (who + drift * wander)
    feats[~person] = common + spread * clutter_base[clutter[~person]]
    feats = _unit(feats + white * rng.normal(size=(n, dim)) / np.sqrt(dim))
    s2t = s2t_scale * c + rng.normal(0.0, s2t_noise, n)
    s2t[~person] = rng.uniform(-1.0, 1.0, (~person).sum())
    s2t[rng.random(n) < undefined_rate] = np.nan
    kps = synthetic_keypoints(det[:, 2:6], s2t, rng)
    return feats.astype(np.float32), kps
