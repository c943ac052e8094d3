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
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from scipy.optimize import linear_sum_assignment

from analysis.iou import iou_matrix

BOX = ["left", "top", "width", "height"]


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
    """
    id_cols = ["track_id", "global_id", "final_global_id"]
    out: list[pd.DataFrame] = []
    t_groups = {k: g for k, g in tracks.groupby(["camera", "frame"], sort=False)}
    for key, gt in truth.groupby(["camera", "frame"], sort=True):
        hyp = t_groups.get(key)
        if hyp is None or len(hyp) == 0:
            continue
        m = iou_matrix(gt[BOX].to_numpy(np.float64), hyp[BOX].to_numpy(np.float64))
        rows, cols = linear_sum_assignment(np.where(m >= iou, m, 0.0), maximize=True)
        ok = m[rows, cols] >= iou
        rows, cols = rows[ok], cols[ok]
        part = hyp.iloc[cols][["camera", "frame", "time", *id_cols]].reset_index(drop=True)
        part.insert(3, "person_id", gt["person_id"].to_numpy()[rows])
        out.append(part)
    if not out:
        cols = ["camera", "frame", "time", "person_id", *id_cols]
        return pd.DataFrame({c: [] for c in cols})
    return pd.concat(out, ignore_index=True)


def _mode(values: pd.Series) -> int:
    counts = values.value_counts()
    best = counts[counts == counts.max()].index
    return int(min(best))  # ties broken by the smallest id, deterministically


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
    cov = covered_rows(truth, tracks)
    delays: list[float] = []
    never = 0
    consistent: list[bool] = []
    for _, rows in cov.groupby("person_id", sort=True):
        per_cam = {cam: g.sort_values("time", kind="stable") for cam, g in rows.groupby("camera")}
        if len(per_cam) < 2:
            continue
        final = {cam: _mode(g["final_global_id"]) for cam, g in per_cam.items()}
        first = {cam: float(g["time"].iloc[0]) for cam, g in per_cam.items()}
        cams = sorted(per_cam, key=lambda c: (first[c], c))
        for i, a in enumerate(cams):
            for b in cams[i + 1 :]:
                consistent.append(final[a] == final[b])
                g = per_cam[b]
                hit = g["time"].to_numpy()[g["global_id"].to_numpy() == final[a]]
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
