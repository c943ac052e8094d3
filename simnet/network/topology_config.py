"""Scenario sub-section ``network.topology``: which nodes are linked.

Static kinds build a networkx graph once; ``range`` derives links from platform
positions on a period; ``trace`` replays a contact trace in The ONE's format.
Random generators take their seed from the run's ``network/topology`` stream.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field

from simnet.configbase import Section


class FullTopology(Section):
    """Every node linked to every other."""

    kind: Literal["full"] = "full"


class RingTopology(Section):
    """Nodes in scenario order on a cycle."""

    kind: Literal["ring"] = "ring"


class LineTopology(Section):
    """Nodes in scenario order on a path."""

    kind: Literal["line"] = "line"


class StarTopology(Section):
    """One hub linked to every other node."""

    kind: Literal["star"] = "star"
    center: str | None = Field(None, description="hub node id; null = the first node")


class GridTopology(Section):
    """A rows × cols lattice filled row-major in scenario order (4-neighbourhood)."""

    kind: Literal["grid"] = "grid"
    rows: int = Field(ge=1, description="number of rows; cols = ceil(nodes / rows)")
    periodic: bool = Field(
        False, description="wrap around (torus); needs at least 3 rows and 3 columns"
    )


class RandomGeometricTopology(Section):
    """Nodes at random points of the unit square, linked within ``radius``."""

    kind: Literal["random_geometric"] = "random_geometric"
    radius: float = Field(gt=0, description="link radius in unit-square coordinates")
    connected: bool = Field(False, description="redraw until the graph is connected")


class ErdosRenyiTopology(Section):
    """G(n, p): every pair linked independently with probability ``p``."""

    kind: Literal["erdos_renyi"] = "erdos_renyi"
    p: float = Field(ge=0, le=1, description="edge probability")
    connected: bool = Field(False, description="redraw until the graph is connected")


class EdgesTopology(Section):
    """An explicit edge list."""

    kind: Literal["edges"] = "edges"
    edges: list[tuple[str, str]] = Field(default_factory=list)
    directed: bool = Field(False, description="an edge [a, b] links a → b only")


class FileTopology(Section):
    """A graph file networkx reads: GraphML, or an edge list (``a b`` per line, # comments)."""

    kind: Literal["file"] = "file"
    path: Path
    format: Literal["graphml", "edgelist"] = "edgelist"
    directed: bool = False


class RangeTopology(Section):
    """Links between platforms closer than ``range_m`` (3-D distance), updated every ``period``."""

    kind: Literal["range"] = "range"
    range_m: float = Field(gt=0, description="hard communication range, m")
    period: float = Field(1.0, gt=0, description="update period of the link set, s")


class TraceTopology(Section):
    """Contact trace in The ONE's format: ``<time> CONN <a> <b> up|down`` per line.

    All links start down. ``ids: name`` reads node tokens as node ids; ``ids: index``
    reads integers as positions in the scenario's sensor list minus ``index_base``.
    """

    kind: Literal["trace"] = "trace"
    path: Path
    ids: Literal["name", "index"] = "name"
    index_base: int = Field(0, ge=0, description="the index of the first sensor in the trace")


TopologyConfig = Annotated[
    FullTopology
    | RingTopology
    | LineTopology
    | StarTopology
    | GridTopology
    | RandomGeometricTopology
    | ErdosRenyiTopology
    | EdgesTopology
    | FileTopology
    | RangeTopology
    | TraceTopology,
    Field(discriminator="kind"),
]
