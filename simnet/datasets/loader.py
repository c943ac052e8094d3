"""Load the dataset named by a ``world: {kind: dataset}`` section."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from simnet.datasets.csvfile import read_csv_tracks
from simnet.datasets.derive import annotate
from simnet.datasets.duke import read_duke_mat
from simnet.datasets.mot import load_mot_sequence
from simnet.datasets.multicam import load_multicam
from simnet.datasets.root import data_root, resolve
from simnet.datasets.tables import BoxTable, Sequence
from simnet.errors import InputError
from simnet.world.config import DatasetWorldConfig


def _csv_cameras(cfg: DatasetWorldConfig, path: Path, root: Path) -> dict[str, Sequence]:
    if cfg.fps is None or cfg.image_size is None:
        key = "world.fps" if cfg.fps is None else "world.image_size"
        raise InputError("required for the csv format", key=key)
    gts = read_csv_tracks(path, cfg.columns)
    dets: dict[str, BoxTable] = {}
    if cfg.detections is not None:
        det_path = resolve(root, cfg.detections, key="world.detections")
        dets = read_csv_tracks(det_path, cfg.columns, detections=True)
    n_frames = max(int(t.frame.max()) for t in [*gts.values(), *dets.values()] if len(t))
    width, height = cfg.image_size
    return {
        cam: Sequence(cam, cfg.fps, n_frames, width, height, gt, dets.get(cam), path=str(path))
        for cam, gt in gts.items()
    }


def load_dataset(cfg: DatasetWorldConfig, base_dir: Path) -> tuple[Path, dict[str, Sequence]]:
    """The data root in use and the cameras of the dataset, keyed by camera name.

    Ground truth is annotated with visibility (where the files lack it) and headings
    (:func:`simnet.datasets.derive.annotate`).

    Raises
    ------
    InputError
        Missing or malformed files, or options the format does not support.
    """
    root = data_root(cfg.root, Path(base_dir))
    path = resolve(root, cfg.sequence)
    if cfg.format == "mot":
        seq = load_mot_sequence(path, cfg.flavour)
        cams = {seq.name: seq}
    elif cfg.format == "multicam":
        cams = load_multicam(path, cfg.flavour)
    elif cfg.format == "duke":
        if cfg.detections is not None:
            raise InputError("not supported for the duke format", key="world.detections")
        cams = read_duke_mat(path, cfg.duke_cameras, cfg.duke_frames)
    else:
        cams = _csv_cameras(cfg, path, root)
    if cfg.fps is not None and cfg.format != "csv":
        cams = {k: replace(s, fps=cfg.fps) for k, s in cams.items()}
    hfov = float(np.radians(cfg.assumed_hfov))
    return root, {k: annotate(s, hfov, cfg.heading_window) for k, s in cams.items()}
