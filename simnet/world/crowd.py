"""Crowd state and its integration step: steering to targets, turning, collision avoidance.

Each walker steers toward its current target at its desired speed. The velocity relaxes to
the desired velocity with time constant ``relaxation`` (so direction changes are smooth
curves), optionally plus an anticipatory social-force repulsion from walkers closer than
``cutoff`` (:func:`avoidance_acceleration`). The facing direction turns toward the direction
of travel at no more than ``max_turn_rate``; walkers that stand still keep their facing
direction.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from simnet.world.base import WorldState
from simnet.world.config import SpeedConfig, SteeringConfig


def truncated_normal(
    rng: np.random.Generator, mean: float, std: float, lo: float, hi: float, n: int
) -> np.ndarray:
    """``n`` draws of ``N(mean, std)`` restricted to ``[lo, hi]`` (by rejection)."""
    out = np.empty(n)
    todo = np.arange(n)
    for _ in range(100):
        if len(todo) == 0:
            return out
        x = mean + std * rng.standard_normal(len(todo))
        ok = (x >= lo) & (x <= hi)
        out[todo[ok]] = x[ok]
        todo = todo[~ok]
    out[todo] = np.clip(mean, lo, hi)
    return out


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to ``[-π, π)`` rad."""
    return (np.asarray(a) + np.pi) % (2 * np.pi) - np.pi


@dataclass
class Crowd:
    """Arrays describing the walkers present (row i = one walker).

    Attributes
    ----------
    ids : (n,) int64; pos, vel, target : (n, 2) m, m/s, m; heading : (n,) rad;
    speed : (n,) desired speed m/s; height, width : (n,) m; wait : (n,) remaining pause, s.
    """

    ids: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    pos: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    vel: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    target: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    heading: np.ndarray = field(default_factory=lambda: np.zeros(0))
    speed: np.ndarray = field(default_factory=lambda: np.zeros(0))
    height: np.ndarray = field(default_factory=lambda: np.zeros(0))
    width: np.ndarray = field(default_factory=lambda: np.zeros(0))
    wait: np.ndarray = field(default_factory=lambda: np.zeros(0))

    _FIELDS = ("ids", "pos", "vel", "target", "heading", "speed", "height", "width", "wait")

    def __len__(self) -> int:
        return len(self.ids)

    def add(self, **arrays: np.ndarray) -> None:
        """Append walkers; every field must be given with the same number of rows."""
        for name in self._FIELDS:
            setattr(self, name, np.concatenate([getattr(self, name), arrays[name]]))

    def keep(self, mask: np.ndarray) -> None:
        """Keep only the rows where ``mask`` is true."""
        for name in self._FIELDS:
            setattr(self, name, getattr(self, name)[mask])

    def snapshot(self, t: float, t_grid: float) -> WorldState:
        """The state at ``t`` s, extrapolated from the grid time ``t_grid`` with the velocity."""
        xy = self.pos + (t - t_grid) * self.vel
        return WorldState(
            float(t),
            self.ids.copy(),
            xy,
            self.vel.copy(),
            self.heading.copy(),
            self.height.copy(),
            self.width.copy(),
        )


def draw_bodies(
    rng: np.random.Generator,
    n: int,
    height: tuple[float, float],
    width: tuple[float, float],
) -> tuple[np.ndarray, np.ndarray]:
    """Body heights and widths ``(n,)`` m, normal within three standard deviations."""
    hm, hs = height
    wm, ws = width
    h = truncated_normal(rng, hm, hs, max(0.3, hm - 3 * hs), hm + 3 * hs, n)
    w = truncated_normal(rng, wm, ws, max(0.1, wm - 3 * ws), wm + 3 * ws, n)
    return h, w


def draw_speeds(rng: np.random.Generator, cfg: SpeedConfig, n: int) -> np.ndarray:
    """Desired walking speeds ``(n,)`` m/s."""
    return truncated_normal(rng, cfg.mean, cfg.std, cfg.min, cfg.max, n)


def avoidance_acceleration(crowd: Crowd, cfg: SteeringConfig) -> np.ndarray:
    """Anticipatory social-force repulsion ``(n, 2)`` m/s² between nearby walkers.

    For each pair closer than the cutoff, the separation is predicted at the time of closest
    approach (clipped to ``[0, avoidance_horizon]`` s, constant velocities) and the walker is
    pushed away along the predicted separation with ``A · exp((r_i + r_j - d) / B)``
    (Zanlungo, Ikeda & Kanda 2011: collision-prediction social force).
    """
    n = len(crowd)
    if n < 2:
        return np.zeros((n, 2))
    d = crowd.pos[:, None, :] - crowd.pos[None, :, :]
    dist = np.hypot(d[..., 0], d[..., 1])
    np.fill_diagonal(dist, np.inf)
    near = dist < cfg.avoidance_cutoff
    if not near.any():
        return np.zeros((n, 2))
    dv = crowd.vel[:, None, :] - crowd.vel[None, :, :]
    dv2 = (dv**2).sum(axis=-1)
    t_star = np.clip(-(d * dv).sum(axis=-1) / np.maximum(dv2, 1e-9), 0.0, cfg.avoidance_horizon)
    sep = d + t_star[..., None] * dv
    sep_n = np.hypot(sep[..., 0], sep[..., 1])
    radii = 0.5 * (crowd.width[:, None] + crowd.width[None, :])
    mag = np.where(
        near, cfg.avoidance_strength * np.exp((radii - sep_n) / cfg.avoidance_range), 0.0
    )
    unit = sep / np.maximum(sep_n, 1e-6)[..., None]
    return (mag[..., None] * unit).sum(axis=1)


def step_crowd(crowd: Crowd, dt: float, cfg: SteeringConfig, max_speed: float) -> np.ndarray:
    """Advance every walker by ``dt`` s in place.

    Returns
    -------
    ndarray, shape (n,), bool
        Walkers that reached their target this step (and are not pausing).
    """
    if len(crowd) == 0:
        return np.zeros(0, bool)
    to_target = crowd.target - crowd.pos
    dist = np.hypot(to_target[:, 0], to_target[:, 1])
    moving = crowd.wait <= 0
    desired = np.where(
        (moving & (dist > 1e-9))[:, None],
        to_target / np.maximum(dist, 1e-9)[:, None] * np.minimum(crowd.speed, dist / dt)[:, None],
        0.0,
    )
    gain = min(1.0, dt / cfg.relaxation)
    acc = (desired - crowd.vel) * (gain / dt)
    if cfg.avoidance:
        acc = acc + avoidance_acceleration(crowd, cfg)
    vel = crowd.vel + acc * dt
    spd = np.hypot(vel[:, 0], vel[:, 1])
    cap = 1.2 * max_speed
    vel = np.where((spd > cap)[:, None], vel * (cap / np.maximum(spd, 1e-9))[:, None], vel)
    crowd.vel = vel
    crowd.pos = crowd.pos + vel * dt
    spd = np.hypot(vel[:, 0], vel[:, 1])
    want = np.arctan2(vel[:, 1], vel[:, 0])
    turn = np.clip(
        wrap_angle(want - crowd.heading),
        -np.radians(cfg.max_turn_rate) * dt,
        np.radians(cfg.max_turn_rate) * dt,
    )
    crowd.heading = wrap_angle(np.where(spd > 0.05, crowd.heading + turn, crowd.heading))
    crowd.wait = np.maximum(crowd.wait - dt, 0.0)
    left = np.hypot(*(crowd.target - crowd.pos).T)
    reach = np.maximum(0.3, 2.0 * crowd.speed * dt)
    return moving & (left < reach)
