"""Cross-camera identity agreement: how fast and how consistently cameras agree on a person.

Two figures, from a run's ``truth`` and ``tracks`` tables:

- **agreement time**: for a person tracked by camera *a* and later first tracked by camera
  *b*, the time from that first sighting in *b* until *b*'s online global id for the person
  equals the id *a*'s track of the person ends with (its final label, the most frequent
  ``final_global_id`` over the person's rows in *a*). Pairs that never agree are counted
  in ``agreement_never``;
- **consistent pairs**: over every person and pair of cameras that both tracked them, the
  fraction whose final labels (most frequent ``final_global_id`` per camera) are equal.

A track row "covers" a person when it matches the person's truth box in that frame at
IoU ≥ 0.5 (one-to-one, Hungarian on IoU), the CLEAR MOT matching without its temporal
bonus.

Cost: one stable sort per camera and one vectorised IoU pass over same-frame pairs
(:func:`analysis.frames.align_sequence`); the Hungarian algorithm runs only in frames where
a truth or track row has more than one candidate (elsewhere every candidate pair is the
unique maximum-weight matching), so the pass is O(n log n) in the number of rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import linear_sum_assignment

from analysis.frames import AlignedSequence, align_sequence
from analysis.iou import iou_matrix

BOX = ["left", "top", "width", "height"]
ID_COLUMNS = ["track_id", "global_id", "final_global_id"]
COVERED_COLUMNS = ["camera", "frame", "time", "person_id", *ID_COLUMNS]


def _mot(frame: np.ndarray, ids: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """(n, 6) rows ``frame, id, left, top, width, height`` for :func:`align_sequence`."""
    out = np.empty((len(frame), 6))
    out[:, 0], out[:, 1], out[:, 2:6] = frame, ids, boxes
    return out


def _frame_matches(
    seq: AlignedSequence, gt_boxes: np.ndarray, res_boxes: np.ndarray, iou: float
) -> tuple[np.ndarray, np.ndarray]:
    """One-to-one IoU matches of one camera: (gt row, res row) in frame-sorted row indices.

    ``gt_boxes`` and ``res_boxes`` are the frame-sorted boxes the alignment was built from.
    Matches come out ordered by ground-truth row.
    """
    cand = seq.pair_iou >= iou if iou > 0 else np.ones(len(seq.pair_iou), bool)
    per_gt = np.bincount(seq.pair_gt[cand], minlength=seq.n_gt)
    per_res = np.bincount(seq.pair_res[cand], minlength=seq.n_res)
    n_frames = len(seq.frames)
    gt_frame = np.repeat(np.arange(n_frames), np.diff(seq.gt_start))
    res_frame = np.repeat(np.arange(n_frames), np.diff(seq.res_start))
    bad = np.zeros(n_frames, bool)
    bad[gt_frame[per_gt > 1]] = True
    bad[res_frame[per_res > 1]] = True
    if iou <= 0:  # zero-IoU pairs may be matched too: the Hungarian algorithm everywhere
        bad[:] = True
    easy = cand & ~bad[gt_frame[seq.pair_gt]]
    rows_g, rows_r = [seq.pair_gt[easy]], [seq.pair_res[easy]]
    has_both = (np.diff(seq.gt_start) > 0) & (np.diff(seq.res_start) > 0)
    for k in np.flatnonzero(bad & has_both).tolist():
        g0, g1 = int(seq.gt_start[k]), int(seq.gt_start[k + 1])
        r0, r1 = int(seq.res_start[k]), int(seq.res_start[k + 1])
        m = iou_matrix(gt_boxes[g0:g1], res_boxes[r0:r1])
        r, c = linear_sum_assignment(np.where(m >= iou, m, 0.0), maximize=True)
        ok = m[r, c] >= iou
        rows_g.append(r[ok] + g0)
        rows_r.append(c[ok] + r0)
    g, r = np.concatenate(rows_g), np.concatenate(rows_r)
    order = np.argsort(g, kind="stable")
    return g[order], r[order]


def covered_rows(truth: pd.DataFrame, tracks: pd.DataFrame, iou: float = 0.5) -> pd.DataFrame:
    """Track rows matched to a truth person: camera, frame, time, person_id, global ids.

    Parameters
    ----------
    truth : DataFrame
        ``camera, frame, time, person_id, left, top, width, height``.
    tracks : DataFrame
        ``camera, frame, time, track_id, global_id, final_global_id`` and box columns.
    iou : float
        Minimum IoU of a match.

    Returns
    -------
    DataFrame
        :data:`COVERED_COLUMNS`, one row per match, ordered by camera (sorted), frame and
        the truth rows' order within the frame.
    """
    t_cam = truth["camera"].astype(str).to_numpy(object)
    h_cam = tracks["camera"].astype(str).to_numpy(object)
    parts: dict[str, list[np.ndarray]] = {c: [] for c in COVERED_COLUMNS}
    cams: list[np.ndarray] = []
    h_index = {c: np.flatnonzero(h_cam == c) for c in pd.unique(h_cam)}
    for cam in sorted(pd.unique(t_cam)):
        hi = h_index.get(cam)
        if hi is None or len(hi) == 0:
            continue
        gi = np.flatnonzero(t_cam == cam)
        g_frame = truth["frame"].to_numpy(np.int64)[gi]
        h_frame = tracks["frame"].to_numpy(np.int64)[hi]
        gi = gi[np.argsort(g_frame, kind="stable")]
        hi = hi[np.argsort(h_frame, kind="stable")]
        g_box = truth[BOX].to_numpy(np.float64)[gi]
        h_box = tracks[BOX].to_numpy(np.float64)[hi]
        seq = align_sequence(
            _mot(truth["frame"].to_numpy(np.int64)[gi], np.arange(len(gi)), g_box),
            _mot(tracks["frame"].to_numpy(np.int64)[hi], np.arange(len(hi)), h_box),
        )
        g, r = _frame_matches(seq, g_box, h_box, iou)
        rows = hi[r]
        cams.append(np.full(len(rows), cam, object))
        parts["person_id"].append(truth["person_id"].to_numpy(np.int64)[gi[g]])
        for c in ("frame", "time", *ID_COLUMNS):
            parts[c].append(tracks[c].to_numpy()[rows])
    if not cams:
        return pd.DataFrame({c: [] for c in COVERED_COLUMNS})
    data = {"camera": np.concatenate(cams)}
    data.update({c: np.concatenate(parts[c]) for c in COVERED_COLUMNS[1:]})
    return pd.DataFrame(data)


def agreement_metrics(truth: pd.DataFrame, tracks: pd.DataFrame) -> dict[str, float]:
    """Agreement time (mean, p95, s) and consistent-pair fraction; see the module doc.

    Returns
    -------
    dict
        ``agreement_time_mean``, ``agreement_time_p95`` (s, NaN if no pair agreed),
        ``agreement_pairs`` (pairs with a later camera), ``agreement_never`` (pairs that
        never agreed), ``consistent_pairs`` (fraction, NaN if no person was seen by two
        cameras), ``cross_camera_pairs``.
    """
    return agreement_from_covered(covered_rows(truth, tracks))


def agreement_from_covered(cov: pd.DataFrame) -> dict[str, float]:
    """:func:`agreement_metrics` from the :func:`covered_rows` of every camera.

    ``cov`` needs ``camera`` (names, or integer codes numbered in the sorted order of the
    names), ``time``, ``person_id``, ``global_id`` and ``final_global_id``; rows of one
    camera in table order (as :func:`covered_rows` gives them).
    """
    if not len(cov):
        return agreement_from_cameras([])
    codes, _ = pd.factorize(cov["camera"], sort=True)
    order = np.argsort(codes, kind="stable")
    bounds = np.searchsorted(codes[order], np.arange(codes.max() + 2))
    return agreement_from_cameras(
        [
            camera_agreement(cov.iloc[order[a:b]])
            for a, b in zip(bounds[:-1].tolist(), bounds[1:].tolist(), strict=True)
        ]
    )


@dataclass(frozen=True)
class CameraAgreement:
    """What the agreement figures need of one camera's covered rows (a few rows per person
    and label, however long the run).

    Attributes
    ----------
    person : ndarray, shape (p,), int64
        People the camera covered, ascending.
    first : ndarray, shape (p,), float64
        Time each was first covered, s.
    final : ndarray, shape (p,), int64
        The camera's final label of each: the most frequent ``final_global_id`` over the
        person's covered rows (ties: the smallest).
    label_person, label : ndarray, shape (q,), int64
        Every (person, online ``global_id``) the camera held, sorted by person then label.
    label_first : ndarray, shape (q,), float64
        The first time the camera held that label for that person, s.
    """

    person: np.ndarray
    first: np.ndarray
    final: np.ndarray
    label_person: np.ndarray
    label: np.ndarray
    label_first: np.ndarray

    def first_with(self, person: int, label: int) -> float | None:
        """First time the camera labelled ``person`` with ``label`` (None if never)."""
        lo = np.searchsorted(self.label_person, person, side="left")
        hi = np.searchsorted(self.label_person, person, side="right")
        k = lo + np.searchsorted(self.label[lo:hi], label)
        if k < hi and self.label[k] == label:
            return float(self.label_first[k])
        return None


def _first_per_key(keys: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Distinct rows of ``keys`` (n, k) in ascending order and the smallest value of each."""
    order = np.lexsort((values, *keys.T[::-1]))
    k, v = keys[order], values[order]
    new = np.ones(len(k), bool)
    new[1:] = (k[1:] != k[:-1]).any(axis=1)
    return k[new], v[new]


def camera_agreement(cov: pd.DataFrame) -> CameraAgreement:
    """:class:`CameraAgreement` of one camera's covered rows (``time``, ``person_id``,
    ``global_id``, ``final_global_id``)."""
    person = cov["person_id"].to_numpy(np.int64)
    time = cov["time"].to_numpy(np.float64)
    gid = cov["global_id"].to_numpy(np.int64)
    fid = cov["final_global_id"].to_numpy(np.int64)
    people, first = _first_per_key(person[:, None], time)
    # the mode of final_global_id per person: count (person, fid), keep the largest count,
    # ties to the smallest fid
    pairs, counts = np.unique(np.stack([person, fid], axis=1), axis=0, return_counts=True)
    pick = np.lexsort((pairs[:, 1], -counts, pairs[:, 0]))
    first_of = np.ones(len(pick), bool)
    first_of[1:] = pairs[pick[1:], 0] != pairs[pick[:-1], 0]
    final = pairs[pick[first_of], 1]
    labels, label_first = _first_per_key(np.stack([person, gid], axis=1), time)
    return CameraAgreement(people[:, 0], first, final, labels[:, 0], labels[:, 1], label_first)


class AgreementStream:
    """:func:`camera_agreement` of one camera's covered rows fed in windows of frames.

    Keeps per person the first covered time, per (person, final label) the number of rows
    and per (person, online label) the first time: minima and counts, so the result equals
    :func:`camera_agreement` of all the rows at once.
    """

    def __init__(self) -> None:
        empty = np.zeros(0, np.int64)
        self.people, self.first = empty, np.zeros(0)
        self.modes, self.counts = np.zeros((0, 2), np.int64), empty
        self.labels, self.label_first = np.zeros((0, 2), np.int64), np.zeros(0)

    def add(self, cov: pd.DataFrame) -> None:
        """Add one window's :func:`covered_rows` (``time``, ``person_id``, ``global_id``,
        ``final_global_id``)."""
        if not len(cov):
            return
        person = cov["person_id"].to_numpy(np.int64)
        time = cov["time"].to_numpy(np.float64)
        gid = cov["global_id"].to_numpy(np.int64)
        fid = cov["final_global_id"].to_numpy(np.int64)
        people, self.first = _first_per_key(
            np.concatenate([self.people, person])[:, None], np.concatenate([self.first, time])
        )
        self.people = people[:, 0]
        pairs, inverse = np.unique(
            np.concatenate([self.modes, np.stack([person, fid], axis=1)]),
            axis=0,
            return_inverse=True,
        )
        weights = np.concatenate([self.counts, np.ones(len(person), np.int64)])
        self.counts = np.bincount(inverse.reshape(-1), weights, len(pairs)).astype(np.int64)
        self.modes = pairs
        self.labels, self.label_first = _first_per_key(
            np.concatenate([self.labels, np.stack([person, gid], axis=1)]),
            np.concatenate([self.label_first, time]),
        )

    def result(self) -> CameraAgreement:
        """The camera's :class:`CameraAgreement`."""
        pick = np.lexsort((self.modes[:, 1], -self.counts, self.modes[:, 0]))
        first_of = np.ones(len(pick), bool)
        first_of[1:] = self.modes[pick[1:], 0] != self.modes[pick[:-1], 0]
        final = self.modes[pick[first_of], 1]
        return CameraAgreement(
            self.people,
            self.first,
            final,
            self.labels[:, 0],
            self.labels[:, 1],
            self.label_first,
        )


def agreement_from_cameras(cameras: list[CameraAgreement]) -> dict[str, float]:
    """:func:`agreement_metrics` from each camera's :class:`CameraAgreement`, the cameras in
    the sorted order of their names (their position breaks ties of first sightings)."""
    delays: list[float] = []
    never = 0
    consistent: list[bool] = []
    people = np.unique(np.concatenate([c.person for c in cameras])) if cameras else np.zeros(0)
    where = [dict(zip(c.person.tolist(), range(len(c.person)), strict=True)) for c in cameras]
    for p in people.tolist():
        segs = [
            (float(c.first[w[p]]), k)
            for k, (c, w) in enumerate(zip(cameras, where, strict=True))
            if p in w
        ]
        if len(segs) < 2:
            continue
        segs.sort()
        final = {k: int(cameras[k].final[where[k][p]]) for _, k in segs}
        for i, (_, a) in enumerate(segs):
            for first_b, b in segs[i + 1 :]:
                consistent.append(final[a] == final[b])
                hit = cameras[b].first_with(p, final[a])
                if hit is not None:
                    delays.append(float(hit - first_b))
                else:
                    never += 1
    d = np.asarray(delays)
    return {
        "agreement_time_mean": float(d.mean()) if len(d) else float("nan"),
        "agreement_time_p95": float(np.percentile(d, 95)) if len(d) else float("nan"),
        "agreement_pairs": float(len(d) + never),
        "agreement_never": float(never),
        "consistent_pairs": float(np.mean(consistent)) if consistent else float("nan"),
        "cross_camera_pairs": float(len(consistent)),
    }
