"""Base class of every scenario section: unknown keys are errors."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict


class Section(BaseModel):
    """A strict scenario section (unknown keys are errors, values validated on assignment)."""

    model_config = ConfigDict(extra="forbid", validate_assignment=True)
