"""Ground truth replayed from a recorded dataset."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simnet.datasets.loader import load_dataset
from simnet.datasets.tables import Sequence
from simnet.errors import InputError
from simnet.world.base import World, WorldState
from simnet.world.config import DatasetWorldConfig


class DatasetWorld(World):
    """The people of a recorded dataset at any time.

    ``state(t)`` gathers, for every camera, the ground truth of the frame nearest ``t`` and
    keeps each identity once (the first camera in name order that sees it). Positions are
    the dataset's world coordinates (NaN where it has none), velocities their windowed
    differences, headings the motion-based estimates (:mod:`simnet.datasets.orientation`).
    Body sizes are not recorded: height and width are NaN.

    Parameters
    ----------
    cameras : dict of str to Sequence
        The recorded cameras (annotated ground truth).
    root : Path
        The data root the dataset was read from (feature files resolve against it).
    """

    def __init__(self, cameras: dict[str, Sequence], root: Path) -> None:
        if not cameras:
            raise InputError("dataset has no cameras")
        self.cameras = dict(sorted(cameras.items()))
        self.root = Path(root)

    @classmethod
    def from_config(cls, cfg: DatasetWorldConfig, base_dir: Path) -> DatasetWorld:
        """Load the dataset a ``world: {kind: dataset}`` section names."""
        root, cams = load_dataset(cfg, base_dir)
        return cls(cams, root)

    def camera(self, name: str | None, key: str = "source.camera") -> Sequence:
        """The recorded camera ``name``; None is allowed when there is only one."""
        if name is None:
            if len(self.cameras) == 1:
                return next(iter(self.cameras.values()))
            raise InputError(f"dataset has cameras {list(self.cameras)}: choose one", key=key)
        if name not in self.cameras:
            raise InputError(f"unknown camera {name!r}; have {list(self.cameras)}", key=key)
        return self.cameras[name]

    def state(self, t: float) -> WorldState:
        parts = []
        for seq in self.cameras.values():
            f = seq.frame_at(t)
            if 1 <= f <= seq.n_frames:
                s = seq.gt.at(f)
                if s.stop > s.start:
                    parts.append((seq, s))
        if not parts:
            return WorldState.empty(t)
        ids = np.concatenate([seq.gt.ids[s] for seq, s in parts])
        xy = np.concatenate([seq.gt.xy[s] for seq, s in parts])
        heading = np.concatenate([seq.gt.heading[s] for seq, s in parts])
        vel = np.concatenate([seq.gt.velocity[s] for seq, s in parts])
        ids, first = np.unique(ids, return_index=True)
        nan = np.full(len(ids), np.nan)
        return WorldState(float(t), ids, xy[first], vel[first], heading[first], nan, nan.copy())

    def bounds(self) -> tuple[float, float, float, float] | None:
        xy = np.concatenate([s.gt.xy for s in self.cameras.values()])
        xy = xy[np.isfinite(xy).all(axis=1)]
        if len(xy) == 0:
            return None
        lo, hi = xy.min(axis=0), xy.max(axis=0)
        return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))
