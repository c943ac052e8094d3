"""Platforms (masts, drones, ground robots): where a camera is and where it points."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Pose:
    """A camera pose in the world frame.

    Attributes
    ----------
    x, y, z : float
        Position, m (z = height above the ground plane).
    yaw : float
        Heading of the optical axis, rad, counter-clockwise from +x.
    pitch : float
        Elevation of the optical axis, rad (negative looks down).
    roll : float
        Rotation about the optical axis, rad.
    """

    x: float
    y: float
    z: float
    yaw: float = 0.0
    pitch: float = 0.0
    roll: float = 0.0

    @property
    def position(self) -> np.ndarray:
        """``(3,)`` position, m."""
        return np.array([self.x, self.y, self.z])


# --- scenario section -----------------------------------------------------------------------

from pathlib import Path  # noqa: E402
from typing import Literal  # noqa: E402

from pydantic import Field  # noqa: E402

from simnet.configbase import Section  # noqa: E402
from simnet.mobility import (  # noqa: E402
    FixedMobilityConfig,
    Mobility,
    MobilityConfig,
    build_mobility,
)
from simnet.pose_error import (  # noqa: E402
    PoseErrorConfig,
    PoseErrorProcess,
    default_pose_error,
    pose_sigmas,
)


class PoseConfig(Section):
    """Initial camera pose; angles in degrees."""

    x: float = 0.0
    y: float = 0.0
    z: float = Field(5.0, description="height above ground, m")
    yaw: float = Field(0.0, description="optical axis heading, degrees CCW from +x")
    pitch: float = Field(-20.0, ge=-90, le=90, description="degrees, negative looks down")
    roll: float = Field(0.0, description="degrees")


class PlatformConfig(Section):
    """What carries the camera."""

    kind: Literal["mast", "drone", "robot"] = "mast"
    pose: PoseConfig = PoseConfig()
    mobility: MobilityConfig = Field(default_factory=lambda: MobilityConfig())
    yaw_follows_heading: bool = Field(
        False, description="camera yaw = direction of travel + pose.yaw (drones, robots)"
    )
    pose_error: PoseErrorConfig | None = Field(
        None,
        description="error of the pose the node estimates (GNSS + IMU); default by kind: "
        "zero for masts, consumer GNSS/AHRS figures for drones and robots (docs/ground.md)",
    )

    def resolved_pose_error(self) -> PoseErrorConfig:
        """``pose_error``, or the documented default of the platform's kind."""
        return self.pose_error if self.pose_error is not None else default_pose_error(self.kind)

    @property
    def moving(self) -> bool:
        """True when the platform has a mobility model other than ``fixed``."""
        return not isinstance(self.mobility.root, FixedMobilityConfig)


class Platform:
    """A platform's pose over time."""

    def __init__(
        self,
        cfg: PlatformConfig,
        rng: np.random.Generator,
        base_dir: Path | None = None,
        error_rng: np.random.Generator | None = None,
    ) -> None:
        self.cfg = cfg
        p = cfg.pose
        origin = np.array([p.x, p.y, p.z])
        self.mobility: Mobility = build_mobility(cfg.mobility, origin, rng, base_dir)
        self.pose_error = PoseErrorProcess(cfg.resolved_pose_error(), error_rng)
        if self.pose_error.cfg.has_noise() and error_rng is None:
            raise ValueError("a platform with a pose error needs its error generator")

    def pose_sigmas(self, dt: float | None = None) -> np.ndarray:
        """``(6,)`` std of the estimate's x, y, z (m) and yaw, pitch, roll (rad): absolute,
        or of its change over ``dt`` s (:func:`simnet.pose_error.pose_sigmas`)."""
        return pose_sigmas(self.pose_error.cfg, dt)

    def estimated_pose(self, t: float) -> Pose:
        """The pose the node believes it has at camera time ``t`` s (truth plus error)."""
        if self.pose_error.zero:
            return self.pose(t)
        true = self.pose(t - self.pose_error.cfg.time_offset)
        e = self.pose_error.error(t)
        return Pose(
            true.x + float(e[0]),
            true.y + float(e[1]),
            true.z + float(e[2]),
            true.yaw + float(e[3]),
            true.pitch + float(e[4]),
            true.roll + float(e[5]),
        )

    def pose(self, t: float) -> Pose:
        """Camera pose at ``t`` s."""
        p = self.cfg.pose
        pos = self.mobility.position(t)
        yaw = np.radians(p.yaw)
        if self.cfg.yaw_follows_heading:
            h = self.mobility.heading(t)
            if h is not None:
                yaw = yaw + h
        return Pose(
            float(pos[0]),
            float(pos[1]),
            float(pos[2]),
            float(yaw),
            float(np.radians(p.pitch)),
            float(np.radians(p.roll)),
        )
