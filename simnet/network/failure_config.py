"""Scenario sub-section ``network.failures``: node crashes, link failures, partitions.

A crashed node senses, tracks, sends, receives and forwards nothing; the engine is
told through ``Network.on_node_state`` and restarts the node's tracker on recovery
unless ``keep_state_on_recovery`` is set.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from simnet.configbase import Section


class _Interval(Section):
    at: float = Field(ge=0, description="start, s")
    until: float | None = Field(None, description="end, s; null = until the end of the run")

    @model_validator(mode="after")
    def _ordered(self) -> _Interval:
        if self.until is not None and self.until <= self.at:
            raise ValueError(f"until ({self.until}) must be after at ({self.at})")
        return self


class NodeCrash(_Interval):
    """``node`` is down from ``at`` to ``until``."""

    node: str


class LinkFailure(_Interval):
    """The link ``a``–``b`` is down from ``at`` to ``until``."""

    a: str
    b: str
    directed: bool = Field(False, description="only a → b fails")


class Partition(_Interval):
    """Links between different groups are down from ``at`` to ``until``.

    Nodes in no group form one further group together.
    """

    groups: list[list[str]] = Field(min_length=1)


class RandomCrashes(Section):
    """Crashes at random: up-times and repair times exponential with the given means."""

    mtbf: float = Field(gt=0, description="mean time between failures (up-time), s")
    mttr: float = Field(gt=0, description="mean time to repair (down-time), s")
    nodes: list[str] | None = Field(None, description="null = every node")
    start: float = Field(0.0, ge=0, description="no random crash before, s")


class FailuresConfig(Section):
    """All failures of a run."""

    nodes: list[NodeCrash] = Field(default_factory=list)
    links: list[LinkFailure] = Field(default_factory=list)
    partitions: list[Partition] = Field(default_factory=list)
    random: list[RandomCrashes] = Field(default_factory=list)
    keep_state_on_recovery: bool = Field(
        False, description="a recovered node keeps its tracker state (default: restarts empty)"
    )

    def referenced_nodes(self, prefix: str) -> list[tuple[str, str]]:
        """``(key path, node id)`` for every node named here, keys under ``prefix``."""
        out = [(f"{prefix}.nodes[{i}].node", c.node) for i, c in enumerate(self.nodes)]
        for i, f in enumerate(self.links):
            out += [(f"{prefix}.links[{i}].a", f.a), (f"{prefix}.links[{i}].b", f.b)]
        for i, p in enumerate(self.partitions):
            for j, group in enumerate(p.groups):
                out += [
                    (f"{prefix}.partitions[{i}].groups[{j}][{k}]", n) for k, n in enumerate(group)
                ]
        for i, r in enumerate(self.random):
            out += [(f"{prefix}.random[{i}].nodes[{j}]", n) for j, n in enumerate(r.nodes or [])]
        return out
