"""Scenario section ``network``."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from simnet.configbase import Section


class TopologyConfig(Section):
    """Which nodes are linked."""

    kind: Literal["full", "ring", "star", "line", "edges"] = "full"
    edges: list[tuple[str, str]] = Field(default_factory=list, description="for kind=edges")


class LossConfig(Section):
    """Bernoulli packet loss."""

    kind: Literal["none", "bernoulli"] = "bernoulli"
    p: float = Field(0.0, ge=0, le=1, description="loss probability per message")


class LinkConfig(Section):
    """Per-link parameters (the same in both directions)."""

    latency: float = Field(0.01, ge=0, description="propagation latency, s")
    loss: LossConfig = LossConfig()


class NetworkConfig(Section):
    """The communication network."""

    topology: TopologyConfig = TopologyConfig()
    link: LinkConfig = LinkConfig()
