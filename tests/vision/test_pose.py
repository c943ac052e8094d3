"""BlazePose on real crops: S2T signs follow the walking direction on TUD-Stadtmitte.

Measured (every 4th frame of the ground truth: 290 crops, margin 0.25, mediapipe 0.10.14):
S2T is defined on 77.2 % of the crops, and on the 197 crops of people walking clearly
towards or away from the camera (|cos| > 0.5, speed > 0.3 m/s) its sign agrees with the
direction on 75.6 % (front view: S2T < 0; back view: S2T > 0); the binomial standard error
is 3 points, so the 0.65 threshold sits 3.5 errors below the measurement. Front views agree
on 94.5 % (52 of 55), back views on 68.3 % (97 of 142): 45 of the 48 disagreements are back
views that BlazePose reads as front views (its left/right ambiguity seen from behind).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from tests.vision.motion import toward_camera_cosine
from trackers.orientation import s2t_ratio

FRAME_STEP = 4


def test_s2t_sign_agrees_with_walking_direction(mot15_dir: Path, mediapipe_mod) -> None:
    from analysis.motio import read_mot_file
    from simnet.vision.boxes import sequence_boxes
    from simnet.vision.frames import open_frames
    from simnet.vision.pose import PoseEstimator

    seq = mot15_dir / "TUD-Stadtmitte"
    rows = sequence_boxes(seq, "gt")
    xy = read_mot_file(seq / "gt" / "gt.txt")[:, 7:9]
    cos = toward_camera_cosine(rows.frame, rows.ids, rows.boxes, xy, fps=25.0)
    pick = (rows.frame - 1) % FRAME_STEP == 0
    kps = np.zeros((len(rows), 4, 3))
    frames = open_frames(seq)
    with PoseEstimator(margin=0.25) as est:
        for k, image in frames.iter_frames(np.unique(rows.frame[pick])):
            m = np.flatnonzero(pick & (rows.frame == k))
            kps[m] = est.keypoints(image, rows.boxes[m])
    r = s2t_ratio(kps)
    defined = np.isfinite(r[pick]).mean()
    clear = pick & np.isfinite(r) & (np.abs(np.nan_to_num(cos)) > 0.5)
    agree = float((np.sign(r[clear]) == -np.sign(cos[clear])).mean())
    print(
        f"S2T defined on {defined:.3f} of {pick.sum()} crops; "
        f"sign agreement {agree:.3f} on {clear.sum()}"
    )
    assert defined > 0.5
    assert clear.sum() >= 100
    assert agree >= 0.65  # measured 0.756; chance is 0.5
    # found keypoints lie inside the box grown by the pose margin
    found = kps[pick][:, :, 2] > 0
    b = np.repeat(rows.boxes[pick][:, None, :], 4, axis=1)[found]
    x, y = kps[pick][found][:, 0], kps[pick][found][:, 1]
    assert ((x > b[:, 0] - 0.25 * b[:, 2]) & (x < b[:, 0] + 1.25 * b[:, 2])).mean() > 0.99
    assert ((y > b[:, 1] - 0.25 * b[:, 3]) & (y < b[:, 1] + 1.25 * b[:, 3])).mean() > 0.99


def test_crop_without_person_has_zero_confidence(mediapipe_mod) -> None:
    from simnet.vision.pose import PoseEstimator

    image = np.full((240, 320, 3), 128, np.uint8)
    with PoseEstimator() as est:
        kps = est.keypoints(image, np.array([[100.0, 50.0, 40.0, 120.0], [400.0, 0.0, 10.0, 10.0]]))
    assert kps.shape == (2, 4, 3)
    assert (kps == 0).all()
