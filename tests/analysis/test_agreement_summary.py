"""Agreement figures from per-camera summaries equal the row-level computation exactly.

:func:`analysis.agreement.agreement_from_cameras` keeps, per camera, one row per person and
per (person, label) instead of every covered row; it must give the same figures, bit for
bit, as the row-level rule written out below (the rule the run's ``fusion`` metrics used
before): sort covered rows by person, camera and time; per person and camera, the final
label is the most frequent ``final_global_id`` (ties: smallest); for every later camera b
of a person, the delay is the first time b held a's final label minus b's first sighting.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis.agreement import agreement_from_cameras, agreement_from_covered, camera_agreement


def _mode(values: np.ndarray) -> int:
    uniq, counts = np.unique(values, return_counts=True)
    return int(uniq[np.argmax(counts)])


def row_level(cov: pd.DataFrame) -> dict[str, float]:
    """The row-level rule (see the module doc)."""
    delays: list[float] = []
    never = 0
    consistent: list[bool] = []
    person = cov["person_id"].to_numpy(np.int64)
    cam = cov["camera"].to_numpy(np.int64)
    time = cov["time"].to_numpy(np.float64)
    gid = cov["global_id"].to_numpy(np.int64)
    fid = cov["final_global_id"].to_numpy(np.int64)
    order = np.lexsort((time, cam, person))
    person, cam, time, gid, fid = (a[order] for a in (person, cam, time, gid, fid))
    for p in np.unique(person).tolist():
        segs = []
        for c in np.unique(cam[person == p]).tolist():
            rows = np.flatnonzero((person == p) & (cam == c))
            segs.append((float(time[rows[0]]), c, rows))
        if len(segs) < 2:
            continue
        segs.sort(key=lambda s: (s[0], s[1]))
        final = [_mode(fid[s[2]]) for s in segs]
        for i in range(len(segs)):
            for j in range(i + 1, len(segs)):
                consistent.append(final[i] == final[j])
                rows = segs[j][2]
                hit = time[rows][gid[rows] == final[i]]
                if len(hit):
                    delays.append(float(hit[0] - segs[j][0]))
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


def _random_covered(rng: np.random.Generator, n: int) -> pd.DataFrame:
    cams = rng.integers(0, 5, n)
    return pd.DataFrame(
        {
            "camera": cams,
            "time": rng.integers(0, 40, n) / 10.0,  # coarse: ties in time
            "person_id": rng.integers(1, 9, n),
            "global_id": rng.integers(0, 6, n),
            "final_global_id": rng.integers(0, 4, n),  # ties in the mode
        }
    ).sort_values("camera", kind="stable")


def _same(a: dict[str, float], b: dict[str, float]) -> None:
    assert a.keys() == b.keys()
    for k in a:
        assert (math.isnan(a[k]) and math.isnan(b[k])) or a[k] == b[k], k


@pytest.mark.parametrize("n", [0, 1, 5, 40, 400])
def test_summaries_equal_row_level(n: int) -> None:
    rng = np.random.default_rng(n)
    for _ in range(15):
        cov = _random_covered(rng, n)
        ref = row_level(cov)
        _same(agreement_from_covered(cov), ref)
        parts = [camera_agreement(cov[cov["camera"] == c]) for c in range(5)]
        _same(agreement_from_cameras(parts), ref)  # empty cameras in the list change nothing


def test_hand_case() -> None:
    # person 1: camera 0 from t=0 with final label 7; camera 1 sees them from t=2 with
    # online label 5, then 7 from t=3.5: agreement after 1.5 s; consistent final labels
    cov = pd.DataFrame(
        {
            "camera": [0, 0, 1, 1, 1],
            "time": [0.0, 1.0, 2.0, 3.5, 4.0],
            "person_id": [1, 1, 1, 1, 1],
            "global_id": [7, 7, 5, 7, 7],
            "final_global_id": [7, 7, 7, 7, 7],
        }
    )
    out = agreement_from_covered(cov)
    assert out["agreement_time_mean"] == 1.5
    assert out["agreement_pairs"] == 1.0 and out["agreement_never"] == 0.0
    assert out["consistent_pairs"] == 1.0 and out["cross_camera_pairs"] == 1.0
