"""Real ground-truth crops of a sequence, and synthetic crops drawn on the same boxes.

The calibration compares a real embedder and pose estimator with the synthetic models on
*the same* crops: same people, frames, boxes, relative headings (from the ground truth's
motion), covered fractions and occluders (from depth-ordered box overlap: a box whose
bottom is lower in the image is nearer). :func:`load_crops` gathers the real side from the
per-sequence caches (:mod:`simnet.vision.sequence_cache`); :func:`synthetic_crops` draws
the synthetic side with a given parameter set.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from simnet.datasets.derive import annotate
from simnet.datasets.mot import load_mot_sequence
from simnet.sensing.appearance import AppearanceModel
from simnet.sensing.keypoints import KeypointParams, synth_keypoints
from simnet.sensing.occlusion_mix import hide_covered_keypoints, main_occluder
from simnet.sensing.replay import fallback_heading
from simnet.vision.embedders.base import Embedder
from simnet.vision.pose import PoseEstimator
from simnet.vision.sequence_cache import sequence_features, sequence_keypoints
from trackers.orientation import s2t_ratio

ASSUMED_HFOV = 60.0  # deg, as the replay's default heading estimate
MIN_HEIGHT = 20.0  # px: smaller ground-truth boxes are left out


@dataclass(frozen=True)
class SequenceCrops:
    """Ground-truth crops of one or more sequences (rows aligned across all arrays).

    Attributes
    ----------
    name : str
    frame, ids : ndarray, shape (n,), int64
        Frame (1-based, per sequence) and identity (unique across pooled sequences).
    times : ndarray, shape (n,)
        ``(frame - 1) / fps`` s (pooled sequences are placed one after the other).
    boxes : ndarray, shape (n, 4)
    rel_heading : ndarray, shape (n,)
        Heading relative to the camera from motion, rad (NaN if never seen moving).
    visibility, covered : ndarray, shape (n,)
        Visible fraction (estimated from overlap and truncation) and ``1 - visibility``.
    occluder : ndarray, shape (n,), int64
        Identity of the main occluder (-1: none).
    group : ndarray, shape (n,), int64
        Frame key unique across pooled sequences (the rows seen together).
    features : ndarray, shape (n, D), float32
        The real embedder's features.
    keypoints : ndarray, shape (n, 4, 3)
        The real pose estimator's keypoints.
    """

    name: str
    frame: np.ndarray
    ids: np.ndarray
    times: np.ndarray
    boxes: np.ndarray
    rel_heading: np.ndarray
    visibility: np.ndarray
    covered: np.ndarray
    occluder: np.ndarray
    group: np.ndarray
    features: np.ndarray
    keypoints: np.ndarray

    def __len__(self) -> int:
        return len(self.ids)

    @property
    def s2t(self) -> np.ndarray:
        """Real S2T ratios ``(n,)`` (NaN where undefined)."""
        return s2t_ratio(self.keypoints)

    @property
    def view_angle(self) -> np.ndarray:
        """Relative heading with the replay's fixed per-identity fallback where unknown."""
        return np.where(np.isnan(self.rel_heading), fallback_heading(self.ids), self.rel_heading)


def _occluders(frame: np.ndarray, boxes: np.ndarray, ids: np.ndarray) -> np.ndarray:
    out = np.full(len(frame), -1, np.int64)
    for f in np.unique(frame):
        m = np.flatnonzero(frame == f)
        occ = main_occluder(boxes[m], -(boxes[m, 1] + boxes[m, 3]))
        out[m] = np.where(occ >= 0, ids[m][np.maximum(occ, 0)], -1)
    return out


def load_crops(
    folder: str | Path, embedder: Embedder, cache: str | Path, pose: PoseEstimator | None = None
) -> SequenceCrops:
    """Real crops of one MOTChallenge sequence with video (features and pose cached)."""
    folder = Path(folder)
    seq = annotate(load_mot_sequence(folder), float(np.radians(ASSUMED_HFOV)))
    gt = seq.gt
    keep = gt.boxes[:, 3] >= MIN_HEIGHT
    rows = gt.source_row[keep]
    feats = sequence_features(folder, "gt", embedder, cache)[rows]
    kps = sequence_keypoints(folder, "gt", pose or PoseEstimator(), cache)[rows]
    assert gt.rel_heading is not None
    vis = np.clip(np.nan_to_num(gt.visibility[keep], nan=1.0), 0.0, 1.0)
    frame, ids, boxes = gt.frame[keep], gt.ids[keep], gt.boxes[keep]
    return SequenceCrops(
        name=folder.name,
        frame=frame,
        ids=ids,
        times=(frame - 1) / float(seq.fps),
        boxes=boxes,
        rel_heading=gt.rel_heading[keep],
        visibility=vis,
        covered=1.0 - vis,
        occluder=_occluders(frame, boxes, ids),
        group=frame.astype(np.int64),
        features=feats,
        keypoints=kps,
    )


def pool(parts: list[SequenceCrops]) -> SequenceCrops:
    """Several sequences as one set of crops (identities, times and frames made distinct)."""
    offset_id, offset_t, offset_g = 0, 0.0, 0
    cols: dict[str, list[np.ndarray]] = {k: [] for k in ("ids", "times", "occluder", "group")}
    for p in parts:
        cols["ids"].append(p.ids + offset_id)
        cols["occluder"].append(np.where(p.occluder >= 0, p.occluder + offset_id, -1))
        cols["times"].append(p.times + offset_t)
        cols["group"].append(p.group + offset_g)
        offset_id += int(p.ids.max()) + 1
        offset_t += float(p.times.max()) + 1000.0
        offset_g += int(p.group.max()) + 1

    def cat(name: str) -> np.ndarray:
        return np.concatenate([getattr(p, name) for p in parts])

    return SequenceCrops(
        name="+".join(p.name for p in parts),
        frame=cat("frame"),
        ids=np.concatenate(cols["ids"]),
        times=np.concatenate(cols["times"]),
        boxes=cat("boxes"),
        rel_heading=cat("rel_heading"),
        visibility=cat("visibility"),
        covered=cat("covered"),
        occluder=np.concatenate(cols["occluder"]),
        group=np.concatenate(cols["group"]),
        features=cat("features"),
        keypoints=cat("keypoints"),
    )


def synthetic_crops(
    crops: SequenceCrops,
    looks: dict[str, Any],
    keypoints: KeypointParams,
    seed: int,
    dim: int | None = None,
) -> SequenceCrops:
    """The same crops with synthetic features and keypoints.

    Parameters
    ----------
    crops : SequenceCrops
    looks : dict
        ``AppearanceModel`` keyword parameters (``camera_shift`` is ignored: one camera).
    keypoints : KeypointParams
        Keypoint model (``hide_covered`` uses the crops' boxes of each frame).
    seed : int
        Seeds identities, noise and keypoints.
    dim : int, optional
        Feature dimension (default ``looks["dim"]``, else the real features').
    """
    kw = {k: v for k, v in looks.items() if k not in ("camera_shift", "dim")}
    d = int(looks.get("dim", crops.features.shape[1]) if dim is None else dim)
    rng = np.random.default_rng([seed, 1])
    model = AppearanceModel(dim=d, camera_shift=0.0, rng=rng, seed=seed, **kw)
    angle = crops.view_angle
    feats = model.features(
        crops.ids, angle, 0, time=crops.times, covered=crops.covered, occluder=crops.occluder
    )
    kp_rng = np.random.default_rng([seed, 2])
    kps = synth_keypoints(crops.boxes, angle, crops.visibility, kp_rng, keypoints)
    if keypoints.hide_covered:
        order = np.argsort(crops.group, kind="stable")
        bounds = np.flatnonzero(np.diff(crops.group[order])) + 1
        for m in np.split(order, bounds):
            b = crops.boxes[m]
            src = np.arange(len(m))
            kps[m] = hide_covered_keypoints(kps[m], src, b, -(b[:, 1] + b[:, 3]))
    return replace(crops, features=feats, keypoints=kps)
