"""Loss models of one link direction.

A model decides whether a message of ``n`` fragments sent from time ``t0`` with
``dt`` seconds between fragment starts is lost: it is lost if any fragment is.
Models with state (Gilbert–Elliott) keep one chain per link direction; the
network asks them in increasing time per direction.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

from simnet.network.config import (
    BernoulliLoss,
    DistanceLoss,
    GilbertElliottLoss,
    GilbertElliottTimeLoss,
    LossConfig,
    NoLoss,
)
from simnet.network.draws import DrawStream


class LossModel(ABC):
    """Loss process of one link direction."""

    @abstractmethod
    def lost(self, t0: float, dt: float, n: int) -> bool:
        """Whether a message of ``n`` fragments starting at ``t0`` s is lost."""


class Bernoulli(LossModel):
    """Independent fragment loss with probability ``p``.

    One uniform draw per message: P(lost) = 1 - (1 - p)^n, the same distribution as
    ``n`` independent fragment draws.
    """

    __slots__ = ("_cache", "draws", "p")

    def __init__(self, p: float, draws: DrawStream) -> None:
        self.p = p
        self.draws = draws
        self._cache: dict[int, float] = {}

    def message_loss_probability(self, n: int) -> float:
        """``1 - (1 - p)^n``."""
        q = self._cache.get(n)
        if q is None:
            q = self._cache[n] = 1.0 - (1.0 - self.p) ** n
        return q

    def lost(self, t0: float, dt: float, n: int) -> bool:
        q = self._cache.get(n)
        if q is None:
            q = self.message_loss_probability(n)
        return self.draws.uniform() < q


class GilbertElliottPacket(LossModel):
    """Per-packet Gilbert–Elliott chain (netem ``gemodel``); starts in the good state."""

    __slots__ = ("bad", "draws", "loss_bad", "loss_good", "p", "r")

    def __init__(self, cfg: GilbertElliottLoss, draws: DrawStream) -> None:
        self.p, self.r = cfg.p, cfg.r
        self.loss_good, self.loss_bad = cfg.loss_good, cfg.loss_bad
        self.draws = draws
        self.bad = False

    def stationary_loss(self) -> float:
        """Long-run fragment loss rate ``(r·loss_good + p·loss_bad) / (p + r)``."""
        return (self.r * self.loss_good + self.p * self.loss_bad) / (self.p + self.r)

    def lost(self, t0: float, dt: float, n: int) -> bool:
        u = self.draws.uniform
        lost = False
        for _ in range(n):
            if u() < (self.loss_bad if self.bad else self.loss_good):
                lost = True
            self.bad = (u() >= self.r) if self.bad else (u() < self.p)
        return lost


class GilbertElliottTime(LossModel):
    """Continuous-time Gilbert–Elliott chain advanced lazily to each query time.

    Sojourns are exponential (means ``mean_good``, ``mean_bad`` s). The first state
    is drawn from the stationary distribution so links do not start in sync.
    """

    __slots__ = ("bad", "draws", "loss_bad", "loss_good", "mean_bad", "mean_good", "switch_at")

    def __init__(self, cfg: GilbertElliottTimeLoss, draws: DrawStream, t0: float = 0.0) -> None:
        self.mean_good, self.mean_bad = cfg.mean_good, cfg.mean_bad
        self.loss_good, self.loss_bad = cfg.loss_good, cfg.loss_bad
        self.draws = draws
        self.bad = draws.uniform() < cfg.mean_bad / (cfg.mean_good + cfg.mean_bad)
        mean = self.mean_bad if self.bad else self.mean_good
        self.switch_at = t0 + mean * draws.exponential()

    def bad_at(self, t: float) -> bool:
        """State at ``t`` s (advancing the chain; ``t`` must not decrease)."""
        while t >= self.switch_at:
            self.bad = not self.bad
            mean = self.mean_bad if self.bad else self.mean_good
            self.switch_at += mean * self.draws.exponential()
        return self.bad

    def lost(self, t0: float, dt: float, n: int) -> bool:
        if t0 >= self.switch_at:
            self.bad_at(t0)
        if t0 + (n - 1) * dt < self.switch_at:  # the whole message in one state
            q = self.loss_bad if self.bad else self.loss_good
            if q == 0.0 or q == 1.0:
                return q == 1.0
            return self.draws.uniform() < (q if n == 1 else 1.0 - (1.0 - q) ** n)
        u = self.draws.uniform
        lost = False
        for k in range(n):
            if u() < (self.loss_bad if self.bad_at(t0 + k * dt) else self.loss_good):
                lost = True
        return lost


class Distance(LossModel):
    """Fragment loss ``Φ(10·exponent·log10(d / d50) / sigma_db)`` at the link's distance.

    The distance is set by the range-based topology at each update (``distance``, m).
    """

    __slots__ = ("_k", "d50", "distance", "draws", "p_fragment")

    def __init__(self, cfg: DistanceLoss, draws: DrawStream) -> None:
        self.d50 = cfg.d50
        self._k = 10.0 * cfg.exponent / (cfg.sigma_db * math.sqrt(2.0))
        self.draws = draws
        self.distance = 0.0
        self.p_fragment = 0.0

    def set_distance(self, d: float) -> None:
        """Update the link length, m."""
        self.distance = d
        self.p_fragment = fragment_loss_at(d, self.d50, self._k)

    def lost(self, t0: float, dt: float, n: int) -> bool:
        return self.draws.uniform() < 1.0 - (1.0 - self.p_fragment) ** n


def fragment_loss_at(d: float, d50: float, k: float) -> float:
    """Φ(√2·k·log10(d / d50)) with ``k = 10·exponent / (sigma_db·√2)``; 0 at ``d = 0``."""
    if d <= 0.0:
        return 0.0
    return 0.5 * math.erfc(-k * math.log10(d / d50))


def make_loss(cfg: LossConfig, draws: DrawStream, t0: float = 0.0) -> LossModel | None:
    """The loss model of one link direction, or None for no loss."""
    if isinstance(cfg, NoLoss) or (isinstance(cfg, BernoulliLoss) and cfg.p == 0.0):
        return None
    if isinstance(cfg, BernoulliLoss):
        return Bernoulli(cfg.p, draws)
    if isinstance(cfg, GilbertElliottLoss):
        return GilbertElliottPacket(cfg, draws)
    if isinstance(cfg, GilbertElliottTimeLoss):
        return GilbertElliottTime(cfg, draws, t0)
    if isinstance(cfg, DistanceLoss):
        return Distance(cfg, draws)
    raise TypeError(f"unknown loss config {cfg!r}")
