"""State of one link direction: its parameters, FIFO arrival time, loss chain, up/down."""

from __future__ import annotations

from collections.abc import Callable

from simnet.network.config import (
    ExponentialJitter,
    JitterConfig,
    LinkConfig,
    LinkOverride,
    NoJitter,
    NormalJitter,
    UniformJitter,
)
from simnet.network.draws import DrawStream
from simnet.network.loss import LossModel, make_loss

#: Draws a propagation delay, s (never negative).
DelayFn = Callable[[], float]


def make_delay(latency: float, jitter: JitterConfig, draws: DrawStream) -> DelayFn | None:
    """A sampler of latency + jitter, or None when the delay is the constant ``latency``."""
    if isinstance(jitter, NoJitter):
        return None
    if isinstance(jitter, UniformJitter):
        hi = jitter.max
        return lambda: latency + hi * draws.uniform()
    if isinstance(jitter, NormalJitter):
        std = jitter.std
        return lambda: latency + std * abs(draws.normal())  # truncated at 0: never early
    if isinstance(jitter, ExponentialJitter):
        mean = jitter.mean
        return lambda: latency + mean * draws.exponential()
    raise TypeError(f"unknown jitter config {jitter!r}")


class Link:
    """One direction ``src → dst`` of a link (node indices).

    Attributes
    ----------
    latency : float
        Propagation latency, s.
    delay : DelayFn or None
        Jittered delay sampler; None when the delay is ``latency``.
    byte_rate : float
        Bytes per second; ``inf`` when the rate is unlimited.
    loss : LossModel or None
    fifo : bool
        Arrivals keep their sending order.
    last_arrival : float
        Latest scheduled arrival, s (FIFO).
    present : bool
        The topology has this link now.
    blocks : int
        Active reasons the link is closed (windows, failures).
    epoch : int
        Incremented whenever the link stops being usable; a message in flight sees
        the link went down when the epoch changed.
    """

    __slots__ = (
        "blocks",
        "byte_rate",
        "delay",
        "dst",
        "epoch",
        "fifo",
        "last_arrival",
        "latency",
        "loss",
        "present",
        "src",
    )

    def __init__(
        self,
        src: int,
        dst: int,
        latency: float,
        delay: DelayFn | None,
        rate_bps: float | None,
        loss: LossModel | None,
        fifo: bool,
    ) -> None:
        self.src, self.dst = src, dst
        self.latency, self.delay = latency, delay
        self.byte_rate = float("inf") if rate_bps is None else rate_bps / 8.0
        self.loss = loss
        self.fifo = fifo
        self.last_arrival = float("-inf")
        self.present = False
        self.blocks = 0
        self.epoch = 0


class LinkFactory:
    """Makes the :class:`Link` of a direction from the defaults and the overrides.

    Parameters
    ----------
    default : LinkConfig
        ``network.link``.
    overrides : dict
        ``(src, dst) → LinkOverride`` by node index, one entry per direction.
    jitter_draws, loss_draws : DrawStream
        Streams for delays and for loss decisions.
    """

    def __init__(
        self,
        default: LinkConfig,
        overrides: dict[tuple[int, int], LinkOverride],
        jitter_draws: DrawStream,
        loss_draws: DrawStream,
    ) -> None:
        self.default = default
        self.overrides = overrides
        self.jitter_draws = jitter_draws
        self.loss_draws = loss_draws

    def make(self, src: int, dst: int, now: float) -> Link:
        """A fresh link direction created at ``now`` s (down until the topology adds it)."""
        d = self.default
        o = self.overrides.get((src, dst))
        latency = d.latency if o is None or o.latency is None else o.latency
        jitter = d.jitter if o is None or o.jitter is None else o.jitter
        rate = d.rate_bps if o is None or o.rate_bps is None else o.rate_bps
        loss_cfg = d.loss if o is None or o.loss is None else o.loss
        return Link(
            src,
            dst,
            latency,
            make_delay(latency, jitter, self.jitter_draws),
            rate,
            make_loss(loss_cfg, self.loss_draws, now),
            not d.reorder,
        )
