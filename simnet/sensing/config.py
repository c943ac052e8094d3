"""Scenario sections ``sensors[i].camera`` and ``sensors[i].detector``."""

from __future__ import annotations

from pydantic import Field

from simnet.configbase import Section
from simnet.platform import PlatformConfig


class CameraConfig(Section):
    """A pinhole camera."""

    fps: float = Field(10.0, gt=0, description="frames per second")
    width: int = Field(640, gt=0, description="image width, px")
    height: int = Field(480, gt=0, description="image height, px")
    hfov: float = Field(70.0, gt=0, lt=180, description="horizontal field of view, degrees")
    offset: float = Field(0.0, ge=0, description="time of the first frame, s")
    min_height: float = Field(10.0, ge=0, description="boxes shorter than this are dropped, px")


class DetectorConfig(Section):
    """A detector model: misses, box noise, clutter."""

    p_detect: float = Field(0.9, ge=0, le=1, description="detection probability")
    box_noise: float = Field(0.05, ge=0, description="box noise std as a fraction of box size")
    clutter_rate: float = Field(0.2, ge=0, description="mean false detections per frame")
    feature_dim: int = Field(128, gt=0, description="appearance feature dimension D")


class SensorConfig(Section):
    """One sensor node: a camera on a platform with its detector."""

    id: str = Field(min_length=1, description="unique node id")
    platform: PlatformConfig = PlatformConfig()
    camera: CameraConfig = CameraConfig()
    detector: DetectorConfig = DetectorConfig()
