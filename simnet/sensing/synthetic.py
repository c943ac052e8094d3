"""A camera looking at a synthetic world: projection, occlusion, detector, keypoints, features."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simnet.platform import Pose
from simnet.sensing.appearance import AppearanceModel
from simnet.sensing.base import Observation, Sensor
from simnet.sensing.camera import Intrinsics, clip_boxes, project_people, rotation
from simnet.sensing.detector import DetectorParams, run_detector
from simnet.sensing.keypoints import KeypointParams, projected_keypoints, synth_keypoints
from simnet.sensing.occlusion import visible_fraction
from simnet.sensing.occlusion_mix import detection_cover, hide_covered_keypoints
from simnet.world.base import WorldState
from trackers.types import Detections


@dataclass(frozen=True)
class InView:
    """People in one camera's image this frame (rows of the world state kept).

    Attributes
    ----------
    rows : (m,) int64 rows of the world state; boxes : (m, 4) clipped ltwh px;
    visibility : (m,); depth : (m,) m; rel_heading : (m,) rad (heading minus bearing from the
    camera; 0 = back view).
    """

    rows: np.ndarray
    boxes: np.ndarray
    visibility: np.ndarray
    depth: np.ndarray
    rel_heading: np.ndarray


def people_in_view(
    world: WorldState,
    pose: Pose,
    intr: Intrinsics,
    min_height: float,
    grid: int = 10,
    rot: np.ndarray | None = None,
    min_visibility: float = 0.0,
) -> InView:
    """Project, clip and occlude every person of ``world`` in a camera at ``pose``.

    People behind the camera, outside the image, whose clipped box is shorter than
    ``min_height`` px, or whose visible fraction is below ``min_visibility`` are left out.
    Visibility counts both occlusion by nearer people and truncation at the image border.
    An empty world costs nothing beyond building the empty result.
    """
    if len(world.xy) == 0:
        return _NO_ONE
    proj = project_people(world.xy, world.height, world.width, pose, intr, rot)
    vis = visible_fraction(proj.boxes, proj.depth, (intr.width, intr.height), grid)
    clipped = clip_boxes(proj.boxes, intr.width, intr.height)
    keep = (clipped[:, 3] >= max(min_height, 1e-9)) & (clipped[:, 2] > 0)
    if min_visibility > 0:
        keep &= vis >= min_visibility
    rows = proj.index[keep]
    d = world.xy[rows] - pose.position[:2]
    bearing = np.arctan2(d[:, 1], d[:, 0])
    rel = world.heading[rows] - bearing
    return InView(rows, clipped[keep], vis[keep], proj.depth[keep], rel)


_NO_ONE = InView(np.zeros(0, np.int64), np.zeros((0, 4)), np.zeros(0), np.zeros(0), np.zeros(0))


class SyntheticSensor(Sensor):
    """A pinhole camera with a detector, keypoint and appearance model.

    Parameters
    ----------
    sensor_id : str
    intr : Intrinsics
    fps, offset : float
        Frame rate (1/s) and time of the first frame (s).
    min_height : float
        Truth boxes shorter than this (px) are not in view.
    min_visibility : float
        People less visible than this are not in view (neither truth nor detectable).
    detector : DetectorParams
    keypoints : KeypointParams or None
        None: no keypoints reported.
    appearance : AppearanceModel or None
        None: no features reported.
    camera_index : int
        Index of this camera for the appearance model's colour shift.
    rng : numpy.random.Generator
        Detector stream (misses, noise, clutter, scores, detection order).
    kp_rng : numpy.random.Generator
        Keypoint noise stream.
    grid : int
        Occlusion lattice per box side.
    """

    def __init__(
        self,
        sensor_id: str,
        intr: Intrinsics,
        fps: float,
        offset: float,
        min_height: float,
        detector: DetectorParams,
        keypoints: KeypointParams | None,
        appearance: AppearanceModel | None,
        camera_index: int,
        rng: np.random.Generator,
        kp_rng: np.random.Generator,
        grid: int = 10,
        min_visibility: float = 0.0,
    ) -> None:
        self.sensor_id = sensor_id
        self.intr = intr
        self.fps = float(fps)
        self.offset = float(offset)
        self.n_frames = None
        self.min_height = float(min_height)
        self.detector = detector
        self.keypoints = keypoints
        self.appearance = appearance
        self.camera_index = int(camera_index)
        self.rng = rng
        self.kp_rng = kp_rng
        self.grid = int(grid)
        self.min_visibility = float(min_visibility)
        self._empty: Observation | None = None
        self._silent_when_empty = detector.clutter_rate <= 0 and detector.p_frame_drop <= 0

    @property
    def image_size(self) -> tuple[int, int]:
        return (self.intr.width, self.intr.height)

    def observe(
        self, frame: int, t: float, pose: Pose, world: WorldState, view: InView | None = None
    ) -> Observation:
        """One frame: detections (shuffled, no truth) and the hidden truth.

        ``view`` is this camera's :func:`people_in_view` at ``t`` when already computed (with
        the other cameras of its time, :mod:`simnet.sensing.batch`).
        """
        rot = rotation(pose)
        if view is None:
            view = people_in_view(
                world, pose, self.intr, self.min_height, self.grid, rot, self.min_visibility
            )
        empty = self.empty_frame(view)
        if empty is not None:
            return empty
        out = run_detector(view.boxes, view.visibility, self.detector, self.image_size, self.rng)
        if len(view.rows) == 0 and len(out.scores) == 0:
            return self._nothing()  # the general path would draw no random numbers either
        order = self.rng.permutation(len(out.scores))
        boxes, scores, src = out.boxes[order], out.scores[order], out.source[order]
        true = src >= 0
        person = np.full(len(src), -1, np.int64)
        person[true] = world.ids[view.rows[src[true]]]
        rel = self.rng.uniform(-np.pi, np.pi, len(src))  # clutter: arbitrary "view"
        rel[true] = view.rel_heading[src[true]]
        feats = None
        if self.appearance is not None:
            covered, occluder = self._cover(view, src, world)
            feats = self.appearance.features(
                person, rel, self.camera_index, time=t, covered=covered, occluder=occluder
            )
        kps = None
        if self.keypoints is not None:
            kps = self._keypoints(world, view, boxes, src, rel, pose, rot)
            if self.keypoints.hide_covered:
                kps = hide_covered_keypoints(kps, src, view.boxes, view.depth)
        rows = view.rows
        return Observation(
            detections=Detections(boxes, scores, feats, kps),
            det_person=person,
            truth_ids=world.ids[rows].astype(np.int64),
            truth_boxes=view.boxes,
            truth_visibility=view.visibility,
            truth_xy=world.xy[rows],
        )

    def empty_frame(self, view: InView) -> Observation | None:
        """The frame's observation when ``view`` holds no one and the detector draws nothing
        then (no clutter, no frame drops): no pose or random number is needed. None
        otherwise."""
        if len(view.rows) == 0 and self._silent_when_empty:
            return self._nothing()
        return None

    def _cover(
        self, view: InView, src: np.ndarray, world: WorldState
    ) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Covered fraction and occluder of each detection (None unless mixing is on)."""
        if self.appearance is None or self.appearance.occlusion_mix <= 0:
            return None, None
        ids = world.ids[view.rows]
        return detection_cover(src, view.visibility, view.boxes, view.depth, ids)

    def _nothing(self) -> Observation:
        """The observation of a frame with no one in view and no detection (shared arrays)."""
        if self._empty is None:
            dim = None if self.appearance is None else self.appearance.dim
            feats = None if dim is None else np.zeros((0, dim), np.float32)
            kps = None if self.keypoints is None else np.zeros((0, 4, 3))
            self._empty = Observation(
                detections=Detections(np.zeros((0, 4)), np.zeros(0), feats, kps),
                det_person=np.zeros(0, np.int64),
                truth_ids=np.zeros(0, np.int64),
                truth_boxes=np.zeros((0, 4)),
                truth_visibility=np.zeros(0),
                truth_xy=np.zeros((0, 2)),
            )
        return self._empty

    def _keypoints(
        self,
        world: WorldState,
        view: InView,
        boxes: np.ndarray,
        src: np.ndarray,
        rel: np.ndarray,
        pose: Pose,
        rot: np.ndarray,
    ) -> np.ndarray:
        kps = np.zeros((len(src), 4, 3))
        true = src >= 0
        if true.any():
            s = src[true]
            r = view.rows[s]
            kps[true] = projected_keypoints(
                world.xy[r],
                world.heading[r],
                world.height[r],
                world.width[r],
                view.rel_heading[s],
                view.visibility[s],
                view.boxes[s, 3],
                pose,
                self.intr,
                self.kp_rng,
                self.keypoints,
                rot,
            )
        if (~true).any():
            vis = self.kp_rng.uniform(0.3, 1.0, int((~true).sum()))
            kps[~true] = synth_keypoints(boxes[~true], rel[~true], vis, self.kp_rng, self.keypoints)
        return kps
