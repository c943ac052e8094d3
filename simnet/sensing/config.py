"""Scenario sections ``sensors[i]``: camera, detector, keypoints, appearance, replay source."""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from simnet.configbase import SafeName, Section
from simnet.platform import PlatformConfig
from simnet.sensing.detector import DetectorParams
from simnet.sensing.keypoints import KeypointParams


class CameraConfig(Section):
    """A pinhole camera (square pixels, principal point at the image centre)."""

    fps: float = Field(10.0, gt=0, description="frames per second")
    width: int = Field(640, gt=0, description="image width, px")
    height: int = Field(480, gt=0, description="image height, px")
    hfov: float = Field(70.0, gt=0, lt=180, description="horizontal field of view, degrees")
    offset: float = Field(0.0, ge=0, description="time of the first frame, s")
    min_height: float = Field(10.0, ge=0, description="boxes shorter than this are dropped, px")
    truth_min_visibility: float = Field(
        0.0, ge=0, le=1, description="people less visible than this are left out of the truth"
    )
    occlusion_grid: int = Field(10, ge=2, le=64, description="lattice per box side, occlusion")


class DetectorConfig(Section):
    """A detector model: misses, box noise, clutter, scores (simnet.sensing.detector)."""

    p_detect: float = Field(0.9, ge=0, le=1, description="detection probability, fully visible")
    min_visibility: float = Field(0.1, ge=0, le=1, description="never detected below, fraction")
    full_visibility: float = Field(0.5, ge=0, le=1, description="p_detect reached at, fraction")
    min_height: float = Field(10.0, ge=0, description="never detected below, px")
    full_height: float = Field(30.0, ge=0, description="p_detect reached at, px")
    box_noise: float = Field(
        0.05, ge=0, le=10, description="box noise std as a fraction of box size"
    )
    clutter_rate: float = Field(0.2, ge=0, description="mean false detections per frame")
    clutter_height: float = Field(0.3, gt=0, le=1, description="median clutter height / image")
    clutter_height_spread: float = Field(0.5, ge=0, description="log-normal sigma, clutter size")
    score_true: float = Field(2.5, description="mean logit score of true detections")
    score_clutter: float = Field(0.0, description="mean logit score of clutter")
    score_std: float = Field(1.0, ge=0, description="logit score std")
    score_visibility: float = Field(1.5, ge=0, description="logit penalty for full occlusion")
    p_frame_drop: float = Field(0.0, ge=0, le=1, description="probability a frame is lost")
    feature_dim: int = Field(128, gt=0, description="appearance feature dimension D")

    @model_validator(mode="after")
    def _ordered(self) -> DetectorConfig:
        if self.full_visibility < self.min_visibility:
            raise ValueError("full_visibility must be >= min_visibility")
        if self.full_height < self.min_height:
            raise ValueError("full_height must be >= min_height")
        return self

    def params(self) -> DetectorParams:
        """The model parameters as a plain dataclass."""
        fields = DetectorParams.__dataclass_fields__
        return DetectorParams(**{k: getattr(self, k) for k in fields})


class KeypointConfig(Section):
    """Torso keypoints (simnet.sensing.keypoints); ``enabled: false`` reports none."""

    enabled: bool = True
    base_conf: float = Field(0.9, ge=0, le=1)
    side_drop_near: float = Field(0.2, ge=0, le=1)
    side_drop_far: float = Field(0.7, ge=0, le=1)
    conf_jitter: float = Field(0.05, ge=0)
    min_conf: float = Field(0.05, ge=0, le=1)
    p_missing: float = Field(0.02, ge=0, le=1)
    pixel_noise: float = Field(0.01, ge=0, description="fraction of the box height")
    flip_front: float = Field(0.0, ge=0, le=1, description="left/right swap, front view")
    flip_back: float = Field(0.0, ge=0, le=1, description="left/right swap, back view")
    pose_dropout: float = Field(0.0, ge=0, le=1, description="probability no pose is found")
    lateral_noise: float = Field(
        0.0, ge=0, description="extra horizontal keypoint error std, fraction of box height"
    )
    width_scale: float = Field(
        1.0, gt=0, description="apparent torso width of the pose estimator / the body model's"
    )
    hide_covered: bool = Field(
        False, description="keypoints inside a nearer person's box go missing"
    )

    def params(self) -> KeypointParams:
        """The model parameters as a plain dataclass."""
        fields = KeypointParams.__dataclass_fields__
        return KeypointParams(**{k: getattr(self, k) for k in fields})


class AppearanceConfig(Section):
    """Per-camera appearance effects; identities are set by ``world.appearance``.

    ``kind: image`` (dataset worlds with video, recorded detections): every detection's
    feature is its real crop's, by ``embedder``, and its keypoints BlazePose's (``pose``),
    computed once per sequence, embedder and weights and cached under ``cache``.
    """

    enabled: bool = True
    kind: Literal["model", "image"] = Field(
        "model", description="synthetic features (model) or real crops' features (image)"
    )
    noise: float = Field(0.2, ge=0, description="per-view noise norm relative to the mean look")
    camera_shift: float = Field(0.1, ge=0, description="colour/illumination shift norm")
    embedder: Literal["cnn", "colour_hist"] = Field(
        "colour_hist", description="image: the re-ID embedder of the crops"
    )
    weights: str | None = Field(None, description="image, cnn: checkpoint file (required)")
    pose: bool = Field(True, description="image: keypoints from BlazePose (else the model's)")
    cache: str | None = Field(
        None, description="image: feature cache folder (default $SIMNET_CACHE, ~/.cache/simnet)"
    )

    @model_validator(mode="after")
    def _weights(self) -> AppearanceConfig:
        if self.kind == "image" and self.embedder == "cnn" and self.weights is None:
            raise ValueError("the cnn embedder needs weights")
        return self


class SplitConfig(Section):
    """One of ``count`` virtual cameras tiling the source image along ``axis``."""

    count: int = Field(ge=1, description="number of virtual cameras")
    index: int = Field(ge=0, description="which one (0-based)")
    overlap: float = Field(0.0, ge=0, lt=1, description="overlap between neighbours / strip")
    axis: Literal["x", "y"] = "x"

    @model_validator(mode="after")
    def _index(self) -> SplitConfig:
        if self.index >= self.count:
            raise ValueError(f"index must be < count ({self.count}), got {self.index}")
        return self


class SourceConfig(Section):
    """Where a sensor's frames come from in a ``dataset`` world.

    A replay sensor takes frame rate, image size and frame count from the recording (or the
    virtual camera cut from it); its ``camera`` section and platform pose are not used, its
    ``detector`` section only with ``detections: gt``.
    """

    camera: str | None = Field(None, description="camera of a multi-camera dataset")
    detections: Literal["det", "gt"] = Field(
        "det", description="replay det.txt, or derive detections from gt via the detector model"
    )
    min_score: float | None = Field(None, description="drop replayed detections scoring below")
    iou_threshold: float = Field(0.5, gt=0, le=1, description="det-to-gt identity matching")
    region: tuple[float, float, float, float] | None = Field(
        None, description="virtual camera: left, top, right, bottom of the source image, px"
    )
    split: SplitConfig | None = Field(None, description="virtual camera from an even tiling")
    min_inside: float = Field(
        0.5, gt=0, le=1, description="a box belongs to a virtual camera if this fraction is in it"
    )
    frames: tuple[int, int] | None = Field(
        None, description="virtual camera by time window: first, last source frame (1-based)"
    )
    features: str | None = Field(
        None, description="precomputed features per det.txt row (.npy or .parquet)"
    )

    @model_validator(mode="after")
    def _one_region(self) -> SourceConfig:
        if self.region is not None and self.split is not None:
            raise ValueError("give region or split, not both")
        if self.frames is not None and not 1 <= self.frames[0] <= self.frames[1]:
            raise ValueError(f"frames must satisfy 1 <= first <= last, got {self.frames}")
        if self.region is not None:
            x0, y0, x1, y1 = self.region
            if not (x1 > x0 and y1 > y0):
                raise ValueError(f"region must have right > left and bottom > top: {self.region}")
        return self


class SensorConfig(Section):
    """One sensor node: a camera on a platform with its detector and feature models."""

    id: SafeName = Field(min_length=1, description="unique node id (a safe file name)")
    platform: PlatformConfig = PlatformConfig()
    camera: CameraConfig = CameraConfig()
    detector: DetectorConfig = DetectorConfig()
    keypoints: KeypointConfig = KeypointConfig()
    appearance: AppearanceConfig = AppearanceConfig()
    source: SourceConfig = Field(
        default_factory=SourceConfig, description="dataset worlds only: what this camera replays"
    )
