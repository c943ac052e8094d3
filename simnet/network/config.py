"""Scenario section ``network``: topology, links, interfaces, forwarding, windows, failures.

Units: seconds, bits per second for rates, bytes for sizes, metres for distances.
Every sub-section with alternatives is a union discriminated by its ``kind`` field.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from simnet.configbase import Section
from simnet.network.failure_config import FailuresConfig
from simnet.network.medium_config import IndependentMedium, MediumConfig
from simnet.network.topology_config import TopologyConfig
from simnet.network.window_config import WindowConfig

# --- delay jitter --------------------------------------------------------------------------


class NoJitter(Section):
    """No jitter: every message of a link has the same propagation delay."""

    kind: Literal["none"] = "none"


class UniformJitter(Section):
    """Extra delay drawn uniformly from ``[0, max]`` s."""

    kind: Literal["uniform"] = "uniform"
    max: float = Field(ge=0, description="largest extra delay, s")


class NormalJitter(Section):
    """Extra delay ``N(0, std²)`` s truncated at 0 (half-normal, mean ``std·√(2/π)``).

    A message is never delivered before the link's latency.
    """

    kind: Literal["normal"] = "normal"
    std: float = Field(ge=0, description="standard deviation, s")


class ExponentialJitter(Section):
    """Extra delay drawn from an exponential distribution with mean ``mean`` s."""

    kind: Literal["exponential"] = "exponential"
    mean: float = Field(ge=0, description="mean extra delay, s")


JitterConfig = Annotated[
    NoJitter | UniformJitter | NormalJitter | ExponentialJitter, Field(discriminator="kind")
]

# --- loss ----------------------------------------------------------------------------------


class NoLoss(Section):
    """Every transmitted message arrives."""

    kind: Literal["none"] = "none"


class BernoulliLoss(Section):
    """Each fragment is lost independently with probability ``p``."""

    kind: Literal["bernoulli"] = "bernoulli"
    p: float = Field(0.0, ge=0, le=1, description="loss probability per fragment")


class GilbertElliottLoss(Section):
    """Per-packet Gilbert–Elliott chain (netem ``loss gemodel p r 1-h 1-k``).

    Each fragment is lost with the probability of the current state, then the chain
    moves: good → bad with probability ``p``, bad → good with probability ``r``.
    Stationary loss rate: ``(r·loss_good + p·loss_bad) / (p + r)``.
    """

    kind: Literal["gilbert_elliott"] = "gilbert_elliott"
    p: float = Field(ge=0, le=1, description="P(good → bad) per packet")
    r: float = Field(ge=0, le=1, description="P(bad → good) per packet")
    loss_good: float = Field(0.0, ge=0, le=1, description="loss probability in the good state")
    loss_bad: float = Field(1.0, ge=0, le=1, description="loss probability in the bad state")

    @model_validator(mode="after")
    def _not_frozen(self) -> GilbertElliottLoss:
        if self.p + self.r == 0:
            raise ValueError("p and r cannot both be 0")
        return self


class GilbertElliottTimeLoss(Section):
    """Time-based Gilbert–Elliott: a continuous-time two-state Markov chain.

    The good and bad sojourns are exponential with means ``mean_good`` and
    ``mean_bad`` seconds, so an outage lasts the same whatever the send rate.
    """

    kind: Literal["gilbert_elliott_time"] = "gilbert_elliott_time"
    mean_good: float = Field(gt=0, description="mean duration of a good period, s")
    mean_bad: float = Field(gt=0, description="mean duration of a bad period, s")
    loss_good: float = Field(0.0, ge=0, le=1, description="loss probability in the good state")
    loss_bad: float = Field(1.0, ge=0, le=1, description="loss probability in the bad state")


class DistanceLoss(Section):
    """Loss against distance for range-based links (topology ``kind: range``).

    Log-distance path loss with log-normal shadowing: the probability that a fragment
    is lost at distance ``d`` is ``Φ(10·exponent·log10(d / d50) / sigma_db)`` for
    ``d < range_m`` and 1 beyond the hard range of the topology. At ``d50`` half the
    fragments are lost; ``sigma_db`` sets how gradual the edge is.
    """

    kind: Literal["distance"] = "distance"
    d50: float = Field(gt=0, description="distance with 50 % fragment loss, m")
    exponent: float = Field(3.0, gt=0, description="path-loss exponent")
    sigma_db: float = Field(4.0, gt=0, description="shadowing standard deviation, dB")


LossConfig = Annotated[
    NoLoss | BernoulliLoss | GilbertElliottLoss | GilbertElliottTimeLoss | DistanceLoss,
    Field(discriminator="kind"),
]

# --- links and interfaces ------------------------------------------------------------------


class LinkConfig(Section):
    """Default parameters of every link direction."""

    latency: float = Field(0.01, ge=0, description="propagation latency, s")
    jitter: JitterConfig = Field(default_factory=NoJitter)
    rate_bps: float | None = Field(None, gt=0, description="data rate, bit/s; null = infinite")
    loss: LossConfig = Field(default_factory=NoLoss)
    reorder: bool = Field(False, description="let jitter reorder messages (else FIFO per link)")


class LinkOverride(Section):
    """Parameters of one link direction (or both) that differ from ``network.link``."""

    src: str
    dst: str
    symmetric: bool = Field(True, description="apply to dst → src as well")
    latency: float | None = Field(None, ge=0, description="propagation latency, s")
    jitter: JitterConfig | None = None
    rate_bps: float | None = Field(None, gt=0, description="data rate, bit/s")
    loss: LossConfig | None = None


class InterfaceConfig(Section):
    """Every node's transmitter: one FIFO queue with a busy-until time.

    ``shared`` (a radio): one queue per node; a broadcast is sent once at the
    slowest rate among the receivers and reaches all neighbours. ``per_link``
    (wired): one queue per link direction; a broadcast is one copy per link.
    The buffer holds messages waiting to be sent (not the one being sent).
    """

    kind: Literal["shared", "per_link"] = "shared"
    buffer_bytes: int | None = Field(None, gt=0, description="waiting bytes; null = unlimited")
    buffer_messages: int | None = Field(None, gt=0, description="waiting messages; null = any")
    policy: Literal["drop_tail", "drop_oldest"] = Field(
        "drop_tail", description="on overflow drop the arriving or the oldest waiting message"
    )
    mtu_bytes: int | None = Field(None, gt=0, description="largest fragment; null = no limit")
    header_bytes: int = Field(0, ge=0, description="overhead added to each message, bytes")
    fragment_header_bytes: int = Field(0, ge=0, description="overhead added to each fragment")


class ForwardingConfig(Section):
    """Multi-hop forwarding with duplicate suppression by message id.

    ``flood``: every node rebroadcasts a message the first time it receives it.
    ``gossip``: it sends it on to ``fanout`` random neighbours (one unicast each).
    Nothing is forwarded beyond ``hop_limit`` links or after the delivery TTL.
    """

    kind: Literal["none", "flood", "gossip"] = "none"
    hop_limit: int = Field(1, ge=1, description="links a message may traverse")
    fanout: int = Field(2, ge=1, description="gossip: neighbours each relay sends to")


class DeliveryConfig(Section):
    """What happens to messages when links go down."""

    ttl: float | None = Field(
        30.0, gt=0, description="message lifetime, s: not sent or forwarded after; null = none"
    )
    hold_while_down: bool = Field(
        True, description="keep unicasts to a neighbour whose link is down until it is up or TTL"
    )
    in_flight: Literal["lost", "delivered"] = Field(
        "lost", description="fate of a message on a link that goes down while it travels"
    )


class NetworkConfig(Section):
    """The communication network."""

    topology: TopologyConfig = Field(default_factory=lambda: _default_topology())
    link: LinkConfig = Field(default_factory=LinkConfig)
    links: list[LinkOverride] = Field(default_factory=list)
    interface: InterfaceConfig = Field(default_factory=InterfaceConfig)
    medium: MediumConfig = Field(
        default_factory=IndependentMedium,
        description="independent links (default) or one shared CSMA/CA radio channel",
    )
    forwarding: ForwardingConfig = Field(default_factory=ForwardingConfig)
    delivery: DeliveryConfig = Field(default_factory=DeliveryConfig)
    windows: list[WindowConfig] = Field(default_factory=list)
    failures: FailuresConfig = Field(default_factory=FailuresConfig)

    @model_validator(mode="after")
    def _distance_needs_range(self) -> NetworkConfig:
        losses = [self.link.loss] + [o.loss for o in self.links if o.loss is not None]
        if self.topology.kind != "range" and any(loss.kind == "distance" for loss in losses):
            raise ValueError("loss kind 'distance' needs topology kind 'range'")
        return self


def _default_topology() -> TopologyConfig:
    from simnet.network.topology_config import FullTopology

    return FullTopology()


def referenced_nodes(cfg: NetworkConfig) -> list[tuple[str, str]]:
    """Every node id named in ``cfg`` with its key path.

    Returns
    -------
    list of (str, str)
        ``(key path, node id)``, e.g. ``("network.topology.edges[2][1]", "cam3")``.
    """
    out: list[tuple[str, str]] = []
    topo = cfg.topology
    if topo.kind == "edges":
        for i, edge in enumerate(topo.edges):
            out += [(f"network.topology.edges[{i}][{j}]", n) for j, n in enumerate(edge)]
    if topo.kind == "star" and topo.center is not None:
        out.append(("network.topology.center", topo.center))
    for i, o in enumerate(cfg.links):
        out += [(f"network.links[{i}].src", o.src), (f"network.links[{i}].dst", o.dst)]
    for i, w in enumerate(cfg.windows):
        for j, pair in enumerate(w.links or []):
            out += [(f"network.windows[{i}].links[{j}][{k}]", n) for k, n in enumerate(pair)]
    out += cfg.failures.referenced_nodes("network.failures")
    return out
