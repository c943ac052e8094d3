"""Synthetic worlds integrated on a fixed time grid; random-waypoint walkers."""

from __future__ import annotations

import math

import numpy as np

from simnet.world.base import World, WorldState
from simnet.world.config import SyntheticWorldConfig, WalkersWorldConfig
from simnet.world.crowd import Crowd, draw_bodies, draw_speeds, step_crowd


class SteppedWorld(World):
    """A crowd advanced on the grid ``t_k = k · dt``.

    ``state(t)`` advances to the last grid time ``t_k <= t`` and extrapolates positions by
    ``(t - t_k) · velocity``, so the answer depends only on ``t``, not on how often or by how
    many cameras it is asked. Subclasses implement :meth:`_after_step` (targets, arrivals,
    departures).

    Parameters
    ----------
    cfg : WalkersWorldConfig or WalkwayWorldConfig
    rng : numpy.random.Generator
        The world's stream.
    start : float
        Time of the first grid point, s (negative for a warm-up before t = 0).
    """

    def __init__(
        self, cfg: SyntheticWorldConfig, rng: np.random.Generator, start: float = 0.0
    ) -> None:
        self.cfg = cfg
        self.rng = rng
        self.dt = float(cfg.dt)
        self.crowd = Crowd()
        self._k = math.floor(start / self.dt + 1e-9)
        self._next_id = 1
        self._cache: WorldState | None = None

    @property
    def time(self) -> float:
        """Current grid time, s."""
        return self._k * self.dt

    def new_ids(self, n: int) -> np.ndarray:
        """``n`` fresh person ids (>= 1, never reused)."""
        ids = np.arange(self._next_id, self._next_id + n, dtype=np.int64)
        self._next_id += n
        return ids

    def spawn(self, pos: np.ndarray, target: np.ndarray) -> np.ndarray:
        """Add walkers at ``pos`` (n, 2) heading for ``target`` (n, 2); returns their ids."""
        n = len(pos)
        h, w = draw_bodies(self.rng, n, self.cfg.height, self.cfg.width)
        speed = draw_speeds(self.rng, self.cfg.speed, n)
        d = target - pos
        heading = np.arctan2(d[:, 1], d[:, 0])
        unit = np.stack([np.cos(heading), np.sin(heading)], axis=1)
        ids = self.new_ids(n)
        self.crowd.add(
            ids=ids,
            pos=pos,
            vel=unit * speed[:, None],
            target=target,
            heading=heading,
            speed=speed,
            height=h,
            width=w,
            wait=np.zeros(n),
        )
        return ids

    def advance(self, t: float) -> None:
        """Step the grid until the next grid time would pass ``t``."""
        k_end = math.floor(t / self.dt + 1e-9)
        while self._k < k_end:
            arrived = step_crowd(self.crowd, self.dt, self.cfg.steering, self.cfg.speed.max)
            self._k += 1
            self._after_step(arrived)

    def _after_step(self, arrived: np.ndarray) -> None:
        """Hook: handle walkers that reached their target in the step just taken."""

    def state(self, t: float) -> WorldState:
        """Every person present at ``t`` s (``t`` non-decreasing across calls)."""
        if self._cache is not None and self._cache.t == t:
            return self._cache
        if t < self.time - 1e-9:
            raise ValueError(f"world asked for t={t} s after it reached {self.time} s")
        self.advance(t)
        self._cache = self.crowd.snapshot(t, self.time)
        return self._cache


class RandomWaypointWorld(SteppedWorld):
    """``n_walkers`` people walking between uniformly random waypoints in a rectangle.

    Each leg gets a new target, a new desired speed and, on arrival, a pause drawn uniformly
    from ``pause``. Positions start uniform in the region, already walking.
    """

    def __init__(self, cfg: WalkersWorldConfig, rng: np.random.Generator) -> None:
        super().__init__(cfg, rng)
        self.region = cfg.region
        n = cfg.n_walkers
        self.spawn(self._uniform(n), self._uniform(n))

    def _uniform(self, n: int) -> np.ndarray:
        x0, y0, x1, y1 = self.region
        u = self.rng.random((n, 2))
        return np.stack([x0 + u[:, 0] * (x1 - x0), y0 + u[:, 1] * (y1 - y0)], axis=1)

    def _after_step(self, arrived: np.ndarray) -> None:
        idx = np.flatnonzero(arrived)
        if len(idx) == 0:
            return
        c = self.crowd
        lo, hi = self.cfg.pause
        c.wait[idx] = lo + (hi - lo) * self.rng.random(len(idx))
        c.target[idx] = self._uniform(len(idx))
        c.speed[idx] = draw_speeds(self.rng, self.cfg.speed, len(idx))

    def bounds(self) -> tuple[float, float, float, float]:
        return tuple(float(v) for v in self.region)  # type: ignore[return-value]
