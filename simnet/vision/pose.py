"""Shoulders and hips from crops with BlazePose (mediapipe 0.10.14), in the S2T layout.

mediapipe 0.10.14 is the last release whose wheel contains the pose landmark model
(``pose_landmark_full.tflite``, ``model_complexity=1``); later releases and the other
complexities download models at run time, which this project never does.

Each box is grown by ``margin`` (BlazePose needs context around the person: about 25 % per
side), cut out with its aspect ratio kept onto a square canvas whose remainder beside the
grown box is blanked (so that a neighbour in the context does not steal the detection),
and run through the single-image pose pipeline. MediaPipe's landmarks 12, 11, 24, 23 (the
person's right and left shoulder, right and left hip) become the rows (Rs, Ls, Rh, Lh) of
``trackers.types.Detections.keypoints``, with the landmark's *visibility* as confidence and
coordinates mapped back to image pixels. A crop with no pose found gets confidence 0 and
coordinates 0 for all four keypoints.
"""

from __future__ import annotations

import os
import warnings
from typing import Any

import numpy as np

from simnet.vision import deps
from simnet.vision.crops import crop_boxes

#: MediaPipe pose landmark indices in the S2T order (Rs, Ls, Rh, Lh).
MEDIAPIPE_S2T = (12, 11, 24, 23)


class PoseEstimator:
    """BlazePose on crops of boxes.

    Parameters
    ----------
    margin : float
        Context added around each box before running the model, fraction of the box size
        per side.
    canvas : int
        Side of the square crop the model sees, px.
    min_detection_confidence : float
        MediaPipe's person-detection threshold.
    min_confidence : float
        Keypoints whose visibility is below this are reported with confidence 0.
    """

    def __init__(
        self,
        margin: float = 0.25,
        canvas: int = 256,
        min_detection_confidence: float = 0.5,
        min_confidence: float = 0.0,
    ) -> None:
        self.margin = float(margin)
        self.canvas = int(canvas)
        self.min_detection_confidence = float(min_detection_confidence)
        self.min_confidence = float(min_confidence)
        self._pose: Any = None  # the MediaPipe graph, built on first use

    def _graph(self) -> Any:
        if self._pose is None:
            os.environ.setdefault("GLOG_minloglevel", "2")  # quiet the C++ start-up log
            mp = deps.mediapipe()
            self._pose = mp.solutions.pose.Pose(
                static_image_mode=True,
                model_complexity=1,  # the only model shipped inside the 0.10.14 wheel
                enable_segmentation=False,
                min_detection_confidence=self.min_detection_confidence,
            )
        return self._pose

    def config(self) -> dict[str, float | int | str]:
        """Parameters that determine the output (part of the feature-cache key)."""
        return {
            "model": "mediapipe-0.10.14-pose_landmark_full",
            "margin": self.margin,
            "canvas": self.canvas,
            "letterbox": True,
            "min_detection_confidence": self.min_detection_confidence,
            "min_confidence": self.min_confidence,
        }

    def crop_keypoints(self, crop: np.ndarray) -> np.ndarray:
        """Keypoints ``(4, 3)`` in crop pixels of one BGR crop (zeros when no pose)."""
        cv2 = deps.cv2()
        rgb = cv2.cvtColor(crop, cv2.COLOR_BGR2RGB)
        with warnings.catch_warnings():  # protobuf deprecation noise inside mediapipe
            warnings.simplefilter("ignore", UserWarning)
            result = self._graph().process(rgb)
        out = np.zeros((4, 3))
        if result.pose_landmarks is None:
            return out
        marks = result.pose_landmarks.landmark
        h, w = crop.shape[:2]
        for j, idx in enumerate(MEDIAPIPE_S2T):
            m = marks[idx]
            out[j] = (m.x * w, m.y * h, m.visibility)
        return out

    def keypoints(self, image: np.ndarray, boxes: np.ndarray) -> np.ndarray:
        """Shoulders and hips of the person in each box.

        Parameters
        ----------
        image : ndarray, shape (H, W, 3), uint8
            BGR frame.
        boxes : ndarray, shape (n, 4)
            ``left, top, width, height`` px.

        Returns
        -------
        ndarray, shape (n, 4, 3), float64
            (Rs, Ls, Rh, Lh) x (x px, y px, confidence in [0, 1]) in image coordinates;
            all zeros for crops without a pose.
        """
        size = (self.canvas, self.canvas)
        crops, tf = crop_boxes(
            image, boxes, size, self.margin, keep_aspect=True, pad_value=0, letterbox=True
        )
        out = np.zeros((len(crops), 4, 3))
        for i in np.flatnonzero(tf.valid):
            out[i] = self.crop_keypoints(crops[i])
        xy = tf.to_image(out[:, :, :2])
        out[:, :, :2] = xy
        conf = out[:, :, 2]
        conf[conf < self.min_confidence] = 0.0
        out[conf <= 0.0, :2] = 0.0
        return out

    def close(self) -> None:
        """Release the MediaPipe graph."""
        if self._pose is not None:
            self._pose.close()
            self._pose = None

    def __enter__(self) -> PoseEstimator:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
