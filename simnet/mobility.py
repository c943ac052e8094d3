"""Platform mobility models: where a platform is at time t (m, world frame, z up).

Every model starts from the platform's configured pose position (``origin``) unless
its own data say otherwise (waypoints, CSV trajectories). Altitude (z) is part of
the position, so drones fly at the pose height or at waypoint / trajectory z.
Position queries may come in any time order; models with random legs draw them
lazily but in time order, so results do not depend on the query pattern.
"""

from __future__ import annotations

import bisect
import itertools
import math
from abc import ABC, abstractmethod
from pathlib import Path
from typing import Annotated, Literal

import numpy as np
from pydantic import Field, RootModel, model_validator

from simnet.configbase import Section
from simnet.errors import InputError

# --- configuration -------------------------------------------------------------------------


class FixedMobilityConfig(Section):
    """A platform that does not move (its pose is the platform's ``pose``)."""

    kind: Literal["fixed"] = "fixed"


class WaypointMobilityConfig(Section):
    """Straight legs between waypoints at constant speed, starting at the pose position.

    Waypoints are ``[x, y]`` (at the pose height) or ``[x, y, z]``, m. ``loop`` returns
    to the start and repeats; ``once`` stops at the last waypoint.
    """

    kind: Literal["waypoints"] = "waypoints"
    waypoints: list[tuple[float, float] | tuple[float, float, float]] = Field(min_length=1)
    speed: float = Field(gt=0, description="speed along the (3-D) path, m/s")
    mode: Literal["loop", "once"] = "loop"
    pause: float = Field(0.0, ge=0, description="wait at each waypoint, s")


class RandomWaypointMobilityConfig(Section):
    """Random waypoint in a box: pick a uniform point, travel at a uniform speed, pause.

    ``vmin`` must be positive (with ``vmin = 0`` the mean speed decays over time,
    Yoon, Liu and Noble 2003). Starts at the pose position.
    """

    kind: Literal["random_waypoint"] = "random_waypoint"
    box: tuple[float, float, float, float] = Field(description="xmin, ymin, xmax, ymax, m")
    z: tuple[float, float] | None = Field(None, description="altitude range, m; null = pose z")
    vmin: float = Field(gt=0, description="slowest speed, m/s")
    vmax: float = Field(gt=0, description="fastest speed, m/s")
    pause_max: float = Field(0.0, ge=0, description="pause at each point ~ U[0, pause_max], s")

    @model_validator(mode="after")
    def _ranges(self) -> RandomWaypointMobilityConfig:
        x0, y0, x1, y1 = self.box
        if not (x1 > x0 and y1 > y0):
            raise ValueError(f"box {self.box} must be xmin, ymin, xmax, ymax with max > min")
        if self.vmax < self.vmin:
            raise ValueError(f"vmax ({self.vmax}) must be >= vmin ({self.vmin})")
        if self.z is not None and self.z[1] < self.z[0]:
            raise ValueError(f"z range {self.z} must be (low, high)")
        return self


class ConstantVelocityMobilityConfig(Section):
    """Straight motion from the pose position at ``speed`` along ``heading`` (deg CCW from +x)."""

    kind: Literal["constant_velocity"] = "constant_velocity"
    speed: float = Field(ge=0, description="horizontal speed, m/s")
    heading: float = Field(0.0, description="direction of travel, degrees CCW from +x")
    climb: float = Field(0.0, description="vertical speed, m/s (positive up)")


class TrajectoryMobilityConfig(Section):
    """Positions from a CSV file with header ``time,id,x,y,z`` (s, -, m, m, m).

    Linear interpolation between samples; before the first and after the last
    sample the platform holds its position. ``id`` selects the rows of this
    platform (default: the file must hold a single id).
    """

    kind: Literal["trajectory"] = "trajectory"
    path: Path
    id: str | None = None


AnyMobilityConfig = Annotated[
    FixedMobilityConfig
    | WaypointMobilityConfig
    | RandomWaypointMobilityConfig
    | ConstantVelocityMobilityConfig
    | TrajectoryMobilityConfig,
    Field(discriminator="kind"),
]


class MobilityConfig(RootModel[AnyMobilityConfig]):
    """Section ``platform.mobility``: one of the models above, chosen by ``kind``.

    ``MobilityConfig()`` is a fixed platform; the chosen model is ``.root``.
    """

    root: AnyMobilityConfig = Field(default_factory=FixedMobilityConfig)


# --- models --------------------------------------------------------------------------------


class Mobility(ABC):
    """Position and direction of travel of a platform as a function of time."""

    @abstractmethod
    def position(self, t: float) -> np.ndarray:
        """``(3,)`` position at ``t`` s, m."""

    def heading(self, t: float) -> float | None:
        """Direction of travel, rad CCW from +x, or None when not moving horizontally."""
        return None


class FixedMobility(Mobility):
    """Stays at ``origin``."""

    def __init__(self, origin: np.ndarray) -> None:
        self.origin = np.asarray(origin, dtype=np.float64)

    def position(self, t: float) -> np.ndarray:
        return self.origin.copy()


class ConstantVelocity(Mobility):
    """``origin + t · v`` with ``v`` from speed, heading (rad) and climb rate."""

    def __init__(self, origin: np.ndarray, speed: float, heading: float, climb: float) -> None:
        self.origin = np.asarray(origin, dtype=np.float64)
        self.velocity = np.array([speed * math.cos(heading), speed * math.sin(heading), climb])
        self._heading = heading if speed > 0 else None

    def position(self, t: float) -> np.ndarray:
        return self.origin + t * self.velocity

    def heading(self, t: float) -> float | None:
        return self._heading


class PiecewiseLinear(Mobility):
    """Linear interpolation of ``points`` at ``times``; holds outside the time range.

    Parameters
    ----------
    times : ndarray, shape (k,)
        Strictly increasing sample times, s (equal consecutive times are allowed for
        jumps; the later sample wins).
    points : ndarray, shape (k, 3)
        Positions, m.
    period : float or None
        Repeat the path with this period, s (looping waypoints).
    """

    def __init__(self, times: np.ndarray, points: np.ndarray, period: float | None = None) -> None:
        self.times = [float(t) for t in times]
        self.points = np.asarray(points, dtype=np.float64)
        self.period = period
        self._rows = self.points.tolist()

    def _segment(self, t: float) -> tuple[int, float]:
        """Index ``k`` and fraction ``f`` with position = lerp(points[k], points[k+1], f)."""
        ts = self.times
        if self.period is not None:
            t = ts[0] + (t - ts[0]) % self.period
        if t <= ts[0]:
            return 0, 0.0
        if t >= ts[-1]:
            return len(ts) - 1, 0.0
        k = bisect.bisect_right(ts, t) - 1
        span = ts[k + 1] - ts[k]
        return k, 0.0 if span <= 0 else (t - ts[k]) / span

    def position(self, t: float) -> np.ndarray:
        k, f = self._segment(t)
        a = self._rows[k]
        if f == 0.0:
            return np.array(a)
        b = self._rows[k + 1]
        return np.array(
            [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])]
        )

    def heading(self, t: float) -> float | None:
        k, _ = self._segment(t)
        if k + 1 >= len(self._rows):
            return None
        a, b = self._rows[k], self._rows[k + 1]
        dx, dy = b[0] - a[0], b[1] - a[1]
        if dx == 0.0 and dy == 0.0:
            return None
        return math.atan2(dy, dx)


class RandomWaypoint(Mobility):
    """Random waypoint with legs drawn lazily in time order (see the config)."""

    def __init__(
        self, origin: np.ndarray, cfg: RandomWaypointMobilityConfig, rng: np.random.Generator
    ) -> None:
        self.cfg, self.rng = cfg, rng
        start = [float(v) for v in origin]
        # knots: (time, position); legs alternate travel and pause
        self._times = [0.0]
        self._points = [start]

    def _extend_to(self, t: float) -> None:
        c, rng = self.cfg, self.rng
        x0, y0, x1, y1 = c.box
        while self._times[-1] <= t:
            here = self._points[-1]
            z = here[2] if c.z is None else float(rng.uniform(*c.z))
            dest = [float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)), z]
            speed = float(rng.uniform(c.vmin, c.vmax))
            dist = math.dist(here, dest)
            self._times.append(self._times[-1] + dist / speed)
            self._points.append(dest)
            pause = float(rng.uniform(0.0, c.pause_max)) if c.pause_max > 0 else 0.0
            if pause > 0:
                self._times.append(self._times[-1] + pause)
                self._points.append(dest)

    def _segment(self, t: float) -> tuple[int, float]:
        t = max(t, 0.0)
        self._extend_to(t)
        k = bisect.bisect_right(self._times, t) - 1
        span = self._times[k + 1] - self._times[k]
        return k, 0.0 if span <= 0 else (t - self._times[k]) / span

    def position(self, t: float) -> np.ndarray:
        k, f = self._segment(t)
        a, b = self._points[k], self._points[k + 1]
        return np.array(
            [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]), a[2] + f * (b[2] - a[2])]
        )

    def heading(self, t: float) -> float | None:
        k, _ = self._segment(t)
        a, b = self._points[k], self._points[k + 1]
        if a[0] == b[0] and a[1] == b[1]:
            return None
        return math.atan2(b[1] - a[1], b[0] - a[0])


def waypoint_path(origin: np.ndarray, cfg: WaypointMobilityConfig) -> PiecewiseLinear:
    """The piecewise-linear path of a waypoint configuration."""
    z0 = float(origin[2])
    pts = [[float(v) for v in origin]]
    pts += [[w[0], w[1], w[2] if len(w) == 3 else z0] for w in cfg.waypoints]
    if cfg.mode == "loop":
        pts.append(pts[0])
    times, knots = [0.0], [pts[0]]
    for a, b in itertools.pairwise(pts):
        times.append(times[-1] + math.dist(a, b) / cfg.speed)
        knots.append(b)
        if cfg.pause > 0:
            times.append(times[-1] + cfg.pause)
            knots.append(b)
    period = times[-1] if cfg.mode == "loop" and times[-1] > 0 else None
    return PiecewiseLinear(np.array(times), np.array(knots), period)


def build_mobility(
    cfg: MobilityConfig | AnyMobilityConfig,
    origin: np.ndarray,
    rng: np.random.Generator,
    base_dir: Path | None = None,
) -> Mobility:
    """Build the mobility model of one platform.

    Parameters
    ----------
    cfg : MobilityConfig or one of its members
    origin : ndarray, shape (3,)
        The configured pose position, m.
    rng : numpy.random.Generator
        The platform's stream (random waypoint).
    base_dir : Path, optional
        Folder a relative trajectory path resolves against (default: current folder).
    """
    origin = np.asarray(origin, dtype=np.float64)
    if isinstance(cfg, MobilityConfig):
        cfg = cfg.root
    if isinstance(cfg, FixedMobilityConfig):
        return FixedMobility(origin)
    if isinstance(cfg, ConstantVelocityMobilityConfig):
        return ConstantVelocity(origin, cfg.speed, math.radians(cfg.heading), cfg.climb)
    if isinstance(cfg, WaypointMobilityConfig):
        return waypoint_path(origin, cfg)
    if isinstance(cfg, RandomWaypointMobilityConfig):
        return RandomWaypoint(origin, cfg, rng)
    if isinstance(cfg, TrajectoryMobilityConfig):
        path = cfg.path if cfg.path.is_absolute() or base_dir is None else base_dir / cfg.path
        times, points = read_trajectory_csv(path, cfg.id)
        return PiecewiseLinear(times, points)
    raise InputError(f"unknown mobility kind {getattr(cfg, 'kind', cfg)!r}")


def read_trajectory_csv(path: Path, wanted: str | None) -> tuple[np.ndarray, np.ndarray]:
    """Read the rows of one platform from a ``time,id,x,y,z`` CSV file.

    Returns
    -------
    times : ndarray, shape (k,)
        Non-decreasing sample times, s.
    points : ndarray, shape (k, 3)
        Positions, m.

    Raises
    ------
    InputError
        Missing file, bad header, a malformed line (with its number), decreasing
        times, or no rows for ``wanted`` (or several ids when ``wanted`` is None).
    """
    if not path.is_file():
        raise InputError("file not found", file=path, key="mobility.path")
    lines = path.read_text().splitlines()
    header = [h.strip() for h in lines[0].split(",")] if lines else []
    if header != ["time", "id", "x", "y", "z"]:
        raise InputError(
            f"header must be 'time,id,x,y,z', got {lines[0] if lines else ''!r}", file=path, line=1
        )
    rows: dict[str, list[tuple[int, float, float, float, float]]] = {}
    for lineno, raw in enumerate(lines[1:], start=2):
        if not raw.strip():
            continue
        parts = [p.strip() for p in raw.split(",")]
        try:
            if len(parts) != 5:
                raise ValueError(f"{len(parts)} fields, expected 5")
            t, x, y, z = (float(parts[k]) for k in (0, 2, 3, 4))
            if not all(math.isfinite(v) for v in (t, x, y, z)):
                raise ValueError("values must be finite")
        except ValueError as exc:
            raise InputError(f"{exc} in {raw.strip()!r}", file=path, line=lineno) from None
        rows.setdefault(parts[1], []).append((lineno, t, x, y, z))
    if wanted is None and len(rows) != 1:
        raise InputError(f"file holds ids {sorted(rows)}; set mobility.id", file=path)
    key = wanted if wanted is not None else next(iter(rows))
    if key not in rows:
        raise InputError(f"no rows for id {key!r}", file=path, key="mobility.id")
    mine = rows[key]
    for (_, t0, *_a), (lineno, t1, *_b) in itertools.pairwise(mine):
        if t1 < t0:
            raise InputError(
                f"time {t1} is before the previous sample ({t0})", file=path, line=lineno
            )
    data = np.array([r[1:] for r in mine], dtype=np.float64)
    return data[:, 0], data[:, 1:]
