"""Build the world of a scenario from its ``world`` section."""

from __future__ import annotations

from pathlib import Path

from simnet.rng import RngFactory
from simnet.world.base import World
from simnet.world.config import (
    DatasetWorldConfig,
    WalkersWorldConfig,
    WalkwayWorldConfig,
    WorldConfig,
)
from simnet.world.walkers import RandomWaypointWorld


def build_world(cfg: WorldConfig, rngs: RngFactory, base_dir: Path) -> World:
    """The ground truth of a run.

    Parameters
    ----------
    cfg : WorldConfig
        The validated ``world`` section (``walkers``, ``walkway`` or ``dataset``).
    rngs : RngFactory
        Random streams; the world takes ``"world"``.
    base_dir : Path
        Folder of the scenario file (relative dataset roots resolve against it).

    Returns
    -------
    World
    """
    if isinstance(cfg, WalkersWorldConfig):
        return RandomWaypointWorld(cfg, rngs("world"))
    if isinstance(cfg, WalkwayWorldConfig):
        from simnet.world.walkway import WalkwayWorld

        return WalkwayWorld(cfg, rngs("world"))
    if isinstance(cfg, DatasetWorldConfig):
        from simnet.world.replay import DatasetWorld

        return DatasetWorld.from_config(cfg, Path(base_dir))
    raise TypeError(f"unknown world config {type(cfg).__name__}")
