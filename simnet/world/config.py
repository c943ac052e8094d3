"""Scenario section ``world``."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from simnet.configbase import Section


class SpeedConfig(Section):
    """Walking speed distribution (normal, truncated to [min, max]), m/s."""

    mean: float = Field(1.3, gt=0)
    std: float = Field(0.25, ge=0)
    min: float = Field(0.3, gt=0)
    max: float = Field(2.5, gt=0)


class WorldConfig(Section):
    """Synthetic walkers on a ground plane."""

    kind: Literal["walkers"] = "walkers"
    region: tuple[float, float, float, float] = Field(
        (0.0, 0.0, 40.0, 30.0), description="xmin, ymin, xmax, ymax of the walkable area, m"
    )
    n_walkers: int = Field(20, ge=0, description="people present at any time")
    speed: SpeedConfig = SpeedConfig()
    height: tuple[float, float] = Field((1.75, 0.08), description="body height mean, std, m")
    width: tuple[float, float] = Field((0.5, 0.05), description="body width mean, std, m")
