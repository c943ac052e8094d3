"""Scenario sub-section ``network.windows``: communication windows.

A window lists when links are open; outside it they are closed (down). A window
without ``links`` applies network-wide. A link is usable only while every window
that applies to it is open.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from simnet.configbase import Section


class PeriodicWindow(Section):
    """Open for ``open`` s at the start of every ``period`` s, shifted by ``offset`` s."""

    kind: Literal["periodic"] = "periodic"
    period: float = Field(gt=0, description="s")
    open: float = Field(ge=0, description="open time per period, s")
    offset: float = Field(0.0, ge=0, description="start of the first open interval, s")
    links: list[tuple[str, str]] | None = Field(None, description="null = network-wide")

    @model_validator(mode="after")
    def _open_within_period(self) -> PeriodicWindow:
        if self.open > self.period:
            raise ValueError(f"open ({self.open}) must not exceed period ({self.period})")
        return self


class ScheduleWindow(Section):
    """Open during the listed ``[start, end)`` intervals only."""

    kind: Literal["schedule"] = "schedule"
    open: list[tuple[float, float]] = Field(description="[start, end] open intervals, s")
    links: list[tuple[str, str]] | None = Field(None, description="null = network-wide")

    @model_validator(mode="after")
    def _ordered(self) -> ScheduleWindow:
        last = float("-inf")
        for i, (start, end) in enumerate(self.open):
            if not (start >= 0 and end > start and start >= last):
                raise ValueError(
                    f"open[{i}] = [{start}, {end}]: intervals must be non-negative, "
                    "non-empty and in increasing, non-overlapping order"
                )
            last = end
        return self


WindowConfig = Annotated[PeriodicWindow | ScheduleWindow, Field(discriminator="kind")]
