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


def _mode(values: np.ndarray) -> int:
    """Most frequent value; ties broken by the smallest, deterministically."""
    uniq, counts = np.unique(values, return_counts=True)
    return int(uniq[np.argmax(counts)])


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
    delays: list[float] = []
    never = 0
    consistent: list[bool] = []
    if len(cov):
        person = cov["person_id"].to_numpy(np.int64)
        cam_code, _ = pd.factorize(cov["camera"], sort=True)
        time = cov["time"].to_numpy(np.float64)
        gid = cov["global_id"].to_numpy(np.int64)
        fid = cov["final_global_id"].to_numpy(np.int64)
        order = np.lexsort((time, cam_code, person))  # stable: ties keep the table order
        person, cam_code, time, gid, fid = (a[order] for a in (person, cam_code, time, gid, fid))
        seg = np.flatnonzero(np.diff(person) | np.diff(cam_code)) + 1
        starts = np.concatenate([[0], seg])
        ends = np.concatenate([seg, [len(person)]])
        seg_person = person[starts]
        p_bounds = np.flatnonzero(np.diff(seg_person)) + 1
        for lo, hi in zip(
            np.concatenate([[0], p_bounds]).tolist(),
            np.concatenate([p_bounds, [len(starts)]]).tolist(),
            strict=True,
        ):
            if hi - lo < 2:
                continue
            segs = list(range(lo, hi))
            final = {s: _mode(fid[starts[s] : ends[s]]) for s in segs}
            first = {s: float(time[starts[s]]) for s in segs}
            segs.sort(key=lambda s: (first[s], int(cam_code[starts[s]])))
            for i, a in enumerate(segs):
                for b in segs[i + 1 :]:
                    consistent.append(final[a] == final[b])
                    sl = slice(starts[b], ends[b])
                    hit = time[sl][gid[sl] == final[a]]
                    if len(hit):
                        delays.append(float(hit[0] - first[b]))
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
