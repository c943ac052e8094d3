"""The image path on synthetic worlds: features and keypoints measured on rendered frames.

Where a synthetic sensor would draw features from the statistical appearance model
(:mod:`simnet.sensing.appearance`), :class:`RenderedMeasurement` renders the camera's frame
(:func:`simnet.vision.render.scene.render_view`) and runs the detection boxes through a real
embedder and, optionally, BlazePose — the same code as on recorded video. Walking people
swing their limbs with a phase set by their speed and the time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simnet.platform import Pose
from simnet.sensing.camera import Intrinsics
from simnet.vision.embedders.base import Embedder
from simnet.vision.pose import PoseEstimator
from simnet.vision.render.figure import walk_phase
from simnet.vision.render.palette import Palette
from simnet.vision.render.scene import People, ground_background, render_view
from simnet.world.base import WorldState


@dataclass
class Measurement:
    """What the image path measured on one frame.

    Attributes
    ----------
    image : ndarray, shape (H, W, 3), uint8
        The rendered frame (BGR).
    features : ndarray, shape (n, D), float32
        Unit-norm features of the boxes.
    keypoints : ndarray, shape (n, 4, 3) or None
        (Rs, Ls, Rh, Lh) x (x, y, conf) from BlazePose (None without a pose estimator).
    """

    image: np.ndarray
    features: np.ndarray
    keypoints: np.ndarray | None


class RenderedMeasurement:
    """Render a camera's view of a world state and measure detection boxes on it.

    Parameters
    ----------
    intr : Intrinsics
        The camera.
    embedder : Embedder
    pose : PoseEstimator or None
        Keypoints from BlazePose when given.
    seed : int
        Seed of the clothing palette (use the run's seed: every camera then sees the same
        clothes on the same person).
    """

    def __init__(
        self, intr: Intrinsics, embedder: Embedder, pose: PoseEstimator | None, seed: int
    ) -> None:
        self.intr = intr
        self.embedder = embedder
        self.pose = pose
        self.palette = Palette(seed)
        self._bg_key: tuple[float, ...] | None = None
        self._bg: np.ndarray | None = None

    def _background(self, pose: Pose) -> np.ndarray:
        key = (pose.x, pose.y, pose.z, pose.yaw, pose.pitch, pose.roll)
        if key != self._bg_key or self._bg is None:
            self._bg = ground_background(pose, self.intr)
            self._bg_key = key
        return self._bg

    def render(self, world: WorldState, pose: Pose) -> np.ndarray:
        """The frame ``(H, W, 3) uint8`` BGR the camera at ``pose`` takes of ``world``."""
        speed = np.hypot(world.velocity[:, 0], world.velocity[:, 1])
        phase = walk_phase(speed * world.t, world.height) + (world.ids % 7) * 0.9
        people = People(world.ids, world.xy, world.heading, world.height, world.width, phase)
        return render_view(people, pose, self.intr, self.palette, self._background(pose))

    def measure(self, world: WorldState, pose: Pose, boxes: np.ndarray) -> Measurement:
        """Render the frame and measure ``boxes (n, 4)`` ltwh px on it."""
        image = self.render(world, pose)
        boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
        feats = self.embedder.embed_boxes(image, boxes)
        kps = None if self.pose is None else self.pose.keypoints(image, boxes)
        return Measurement(image, feats, kps)
