"""Scenario section ``fusion``."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from simnet.configbase import Section

Policy = Literal["none", "detections", "full", "mean", "random", "orientation"]


class FusionConfig(Section):
    """What each node shares with its neighbours, and how often."""

    policy: Policy = Field("mean", description="sharing policy")
    period_frames: int = Field(10, gt=0, description="send a gallery every T frames")
    precision: Literal["fp32", "fp16", "int8"] = Field("fp32", description="feature precision")
    match_threshold: float = Field(
        0.6, gt=0, description="largest gallery distance accepted as the same person"
    )
