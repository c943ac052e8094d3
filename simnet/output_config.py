"""Scenario section ``output``."""

from __future__ import annotations

from pydantic import Field

from simnet.configbase import Section


class OutputConfig(Section):
    """What a run writes besides the standard tables."""

    mot: bool = Field(True, description="write mot/<camera>.txt in MOTChallenge format")
    world_rate: float = Field(
        5.0, ge=0, description="sampling rate of the world table, Hz (0 = none)"
    )
    metrics: bool = Field(True, description="compute metrics.json at the end of the run")
