"""Reading a run folder for rendering: cameras, their poses, and who stands where per frame.

A run folder (``/work/notes/outputs.md``) holds the resolved ``scenario.yaml``, the tables
``truth``, ``tracks``, ``platforms`` and ``world`` (Parquet) and ``manifest.json``.

- **Frames.** A camera took frames ``1..n``, ``n = frames + down_frames`` of its node in
  the manifest (or, without a manifest, every ``k`` with ``(k - 1) / fps + offset <
  duration``); frame ``k`` was taken at ``(k - 1) / fps + offset``.
- **Pose.** Position and yaw are interpolated in time from ``platforms`` (sampled at the
  output's ``world_rate``); pitch and roll come from the scenario (platforms keep them
  fixed). Without samples the scenario's pose is used.
- **People.** The ground positions are the ``truth`` rows of the frame (exact at the
  frame's time). Headings are interpolated from ``world`` (angles unwrapped), else taken from
  the motion of the truth positions. Body sizes are solved per person from the truth boxes
  that the image border does not cut (median over frames): the height whose cylinder top
  projects to the box top, and the width whose diameter projects to the box width at the
  person's depth; else the scenario's mean height and width.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from simnet.errors import InputError
from simnet.platform import Pose
from simnet.sensing.camera import Intrinsics, rotation
from simnet.vision.render.figure import walk_phase
from simnet.vision.render.scene import People

TABLES = ("truth", "tracks", "platforms", "world")


@dataclass(frozen=True)
class CameraSpec:
    """One camera of a run.

    Attributes
    ----------
    id : str
    index : int
        Position in ``sensors``.
    n_frames : int
        Frames simulated.
    fps, offset : float
        Frame rate (1/s) and time of frame 1 (s).
    intr : Intrinsics
    pose : Pose
        The scenario's (initial) pose, angles in rad.
    dataset : bool
        True when the world is a dataset replay (real frames exist).
    """

    id: str
    index: int
    n_frames: int
    fps: float
    offset: float
    intr: Intrinsics
    pose: Pose
    dataset: bool

    def frame_time(self, frame: int) -> float:
        """Time of ``frame`` (1-based), s."""
        return (frame - 1) / self.fps + self.offset


def _read_yaml(path: Path) -> dict[str, Any]:
    if not path.is_file():
        raise InputError("not a run folder: scenario.yaml is missing", file=path)
    from simnet.yamlsource import load_yaml

    data = load_yaml(path, what="scenario").data
    if not isinstance(data, dict) or "sensors" not in data:
        raise InputError("expected a resolved scenario with 'sensors'", file=path)
    return data


def _frames_from_duration(duration: float, fps: float, offset: float) -> int:
    """Number of ``k >= 1`` with ``(k - 1) / fps + offset < duration``."""
    if offset >= duration:
        return 0
    n = int(np.ceil((duration - offset) * fps - 1e-9))
    while n > 0 and (n - 1) / fps + offset >= duration:
        n -= 1
    while n / fps + offset < duration:
        n += 1
    return n


@dataclass(frozen=True)
class Replay:
    """What a dataset camera replays: the source frames and how the view is cut from them.

    Attributes
    ----------
    source : str
        Path of the recorded sequence (its frames are looked up there).
    region : tuple of int or None
        ``left, top, right, bottom`` px of the source image, None for the whole image.
    first : int
        Source frame shown as the view's frame 1.
    size : tuple of int
        ``(width, height)`` of the view, px.
    fps, offset : float
        Frame rate and time of frame 1.
    n_frames : int
        Frames of the view.
    """

    source: str
    region: tuple[int, int, int, int] | None
    first: int
    size: tuple[int, int]
    fps: float
    offset: float
    n_frames: int


def _replay(cfg: Any, index: int, world: Any) -> Replay:
    """The :class:`Replay` of sensor ``cfg`` (``sensors[index]``) in a dataset world."""
    from simnet.datasets.virtual import split_regions
    from simnet.sensing.replay import source_sequence

    seq, view = source_sequence(cfg, index, world)
    src = cfg.source
    region = src.region
    if src.split is not None:
        sp = src.split
        region = split_regions(seq.width, seq.height, sp.count, sp.overlap, sp.axis)[sp.index]
    first = 1 if src.frames is None else int(src.frames[0])
    box = None if region is None else tuple(round(v) for v in region)
    size = (int(view.width), int(view.height))
    return Replay(
        seq.path, box, first, size, float(view.fps), float(view.time_offset), int(view.n_frames)
    )


class RunFolder:
    """The parts of a run folder that rendering needs (tables read on first use).

    Parameters
    ----------
    run_dir : path
        A folder written by ``simnet run``.

    Raises
    ------
    InputError
        If ``scenario.yaml`` or a needed table is missing or malformed.
    """

    def __init__(self, run_dir: str | Path) -> None:
        self.path = Path(run_dir)
        if not self.path.is_dir():
            raise InputError("run folder not found", file=self.path)
        self.scenario = _read_yaml(self.path / "scenario.yaml")
        manifest = self.path / "manifest.json"
        self.manifest: dict[str, Any] = {}
        if manifest.is_file():
            try:
                self.manifest = json.loads(manifest.read_text(encoding="utf-8"))
            except json.JSONDecodeError as exc:
                raise InputError(
                    f"not valid JSON ({exc.msg})", file=manifest, line=exc.lineno
                ) from None
        self._tables: dict[str, pd.DataFrame] = {}
        world = self.scenario.get("world", {}) or {}
        self.is_dataset = world.get("kind") == "dataset"
        self.mean_height = float((world.get("height") or (1.75, 0.08))[0])
        self.mean_width = float((world.get("width") or (0.5, 0.05))[0])
        self.seed = int(self.scenario.get("seed", 0))
        self._replays: list[Replay] | None = None

    @property
    def base_dir(self) -> Path:
        """Folder of the original scenario file (relative paths resolve against it)."""
        base = self.manifest.get("base_dir")
        return Path(base) if base else self.path

    def table(self, name: str) -> pd.DataFrame:
        """Table ``name`` (``truth``, ``tracks``, ``platforms``, ``world``)."""
        if name not in self._tables:
            path = self.path / f"{name}.parquet"
            if not path.is_file():
                raise InputError("table missing from the run folder", file=path)
            self._tables[name] = pd.read_parquet(path)
        return self._tables[name]

    # --- cameras --------------------------------------------------------------------------

    def replay(self, index: int) -> Replay:
        """The recorded camera replayed by sensor ``index`` of a dataset run."""
        if self._replays is None:
            from simnet.scenario import load_scenario
            from simnet.world.replay import DatasetWorld

            sc = load_scenario(self.path / "scenario.yaml").scenario
            world = DatasetWorld.from_config(sc.world, self.base_dir)  # type: ignore[arg-type]
            self._replays = [_replay(cfg, i, world) for i, cfg in enumerate(sc.sensors)]
        return self._replays[index]

    def cameras(self) -> list[CameraSpec]:
        """Every camera of the run, in ``sensors`` order."""
        out = []
        stats = self.manifest.get("node_stats", {})
        duration = float(self.scenario.get("duration", 0.0))
        for i, s in enumerate(self.scenario["sensors"]):
            cam = dict(s.get("camera", {}))
            p = (s.get("platform") or {}).get("pose", {})
            if self.is_dataset:  # the recording sets frame rate, clock and image size
                rep = self.replay(i)
                cam.update(fps=rep.fps, offset=rep.offset, width=rep.size[0], height=rep.size[1])
            fps, offset = float(cam.get("fps", 10.0)), float(cam.get("offset", 0.0))
            if s["id"] in stats:
                st = stats[s["id"]]
                n = int(st.get("frames", 0)) + int(st.get("down_frames", 0))
            else:
                n = _frames_from_duration(duration, fps, offset)
                if self.is_dataset:
                    n = min(n, self.replay(i).n_frames)
            width, height = int(cam.get("width", 640)), int(cam.get("height", 480))
            intr = Intrinsics.from_fov(width, height, float(np.radians(cam.get("hfov", 70.0))))
            pose = Pose(
                float(p.get("x", 0.0)), float(p.get("y", 0.0)), float(p.get("z", 5.0)),
                float(np.radians(p.get("yaw", 0.0))), float(np.radians(p.get("pitch", -20.0))),
                float(np.radians(p.get("roll", 0.0))),
            )  # fmt: skip
            out.append(CameraSpec(s["id"], i, n, fps, offset, intr, pose, self.is_dataset))
        return out

    def frame_times(self, cam: CameraSpec) -> np.ndarray:
        """Time of each frame ``1..n`` (s); from the tables where they log the frame."""
        t = cam.offset + np.arange(cam.n_frames) / cam.fps
        for name in ("truth", "tracks"):
            df = self.table(name)
            rows = df[df["camera"] == cam.id]
            if len(rows):
                f = rows["frame"].to_numpy()
                ok = (f >= 1) & (f <= cam.n_frames)
                t[f[ok] - 1] = rows["time"].to_numpy()[ok]
        return t

    def poses(self, cam: CameraSpec, times: np.ndarray) -> list[Pose]:
        """The camera's pose at each of ``times`` (see the module docstring)."""
        plat = self.table("platforms")
        rows = plat[plat["sensor"] == cam.id].sort_values("time", kind="stable")
        if len(rows) == 0:
            return [cam.pose] * len(times)
        ts = rows["time"].to_numpy()
        x, y, z = (np.interp(times, ts, rows[c].to_numpy()) for c in ("x", "y", "z"))
        yaw = np.interp(times, ts, np.unwrap(np.radians(rows["yaw"].to_numpy())))  # degrees
        return [
            Pose(float(a), float(b), float(c), float(w), cam.pose.pitch, cam.pose.roll)
            for a, b, c, w in zip(x, y, z, yaw, strict=True)
        ]

    # --- people ---------------------------------------------------------------------------

    def people(self, cam: CameraSpec, poses: list[Pose]) -> dict[int, People]:
        """The people to draw in each frame of ``cam`` (frames without anyone are absent)."""
        truth = self.table("truth")
        rows = truth[truth["camera"] == cam.id].sort_values(["person_id", "frame"], kind="stable")
        rows = rows[np.isfinite(rows["x"].to_numpy()) & np.isfinite(rows["y"].to_numpy())]
        if len(rows) == 0:
            return {}
        pid = rows["person_id"].to_numpy()
        frame = rows["frame"].to_numpy()
        t = rows["time"].to_numpy()
        xy = rows[["x", "y"]].to_numpy()
        heading = self._headings(pid, t, xy)
        height, width = self._body_sizes(cam, rows, poses)
        step = np.r_[0.0, np.hypot(*np.diff(xy, axis=0).T)]
        step[np.r_[True, pid[1:] != pid[:-1]]] = 0.0
        start = np.r_[True, pid[1:] != pid[:-1]]
        cum = np.cumsum(step)
        dist = cum - np.maximum.accumulate(np.where(start, cum, 0.0))
        phase = walk_phase(dist, height) + (pid % 7) * 0.9
        out: dict[int, People] = {}
        order = np.argsort(frame, kind="stable")
        frames, starts = np.unique(frame[order], return_index=True)
        bounds = np.r_[starts, len(order)]
        for k, a, b in zip(frames, bounds[:-1], bounds[1:], strict=True):
            i = order[a:b]
            out[int(k)] = People(pid[i], xy[i], heading[i], height[i], width[i], phase[i])
        return out

    def _headings(self, pid: np.ndarray, t: np.ndarray, xy: np.ndarray) -> np.ndarray:
        """Heading (rad) per truth row: world table, else motion, else 0."""
        out = np.full(len(pid), np.nan)
        world = self.table("world")
        if len(world):
            world = world.sort_values(["person_id", "time"], kind="stable")
            for p, grp in world.groupby("person_id", sort=False):
                m = pid == p
                if m.any() and len(grp) >= 1:
                    h = np.unwrap(grp["heading"].to_numpy())
                    out[m] = np.interp(t[m], grp["time"].to_numpy(), h)
        missing = np.isnan(out)
        if missing.any():
            for p in np.unique(pid[missing]):
                m = np.flatnonzero(pid == p)
                if len(m) >= 2:
                    v = np.gradient(xy[m], t[m], axis=0)
                    out[m] = np.where(np.isnan(out[m]), np.arctan2(v[:, 1], v[:, 0]), out[m])
        return np.nan_to_num(out, nan=0.0)

    def _body_sizes(
        self, cam: CameraSpec, rows: pd.DataFrame, poses: list[Pose]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Body height and width (m) per truth row, solved from uncut boxes (module doc)."""
        pid = rows["person_id"].to_numpy()
        frame = rows["frame"].to_numpy()
        box = rows[["left", "top", "width", "height"]].to_numpy()
        intr = cam.intr
        uncut = (box[:, 1] > 1.0) & (box[:, 1] + box[:, 3] < intr.height - 1.0)
        uncut &= (box[:, 0] > 1.0) & (box[:, 0] + box[:, 2] < intr.width - 1.0)
        ok = np.flatnonzero(uncut & (frame >= 1) & (frame <= len(poses)))
        h_row = np.full(len(pid), np.nan)
        w_row = np.full(len(pid), np.nan)
        if len(ok):
            h_row[ok], w_row[ok] = self._solve_sizes(
                cam, box[ok], rows[["x", "y"]].to_numpy()[ok], [poses[k - 1] for k in frame[ok]]
            )
        height = np.full(len(pid), self.mean_height)
        width = np.full(len(pid), self.mean_width)
        for p in np.unique(pid):
            m = pid == p
            hs, ws = h_row[m], w_row[m]
            good = (
                np.isfinite(hs)
                & (hs > 0.5)
                & (hs < 2.5)
                & np.isfinite(ws)
                & (ws > 0.1)
                & (ws < 1.5)
            )
            if good.any():
                height[m] = float(np.median(hs[good]))
                width[m] = float(np.median(ws[good]))
        return height, width

    def _solve_sizes(
        self, cam: CameraSpec, box: np.ndarray, xy: np.ndarray, poses: list[Pose]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Height and width (m) that make a person's cylinder project onto ``box (n, 4)``."""
        intr = cam.intr
        rot = np.stack([rotation(p) for p in poses])
        pos = np.stack([p.position for p in poses])
        feet = np.column_stack([xy, np.zeros(len(xy))])
        ray = feet[:, :2] - pos[:, :2]
        ray /= np.maximum(np.linalg.norm(ray, axis=1, keepdims=True), 1e-9)
        # the box top is the cylinder's far-top point seen from above the head, its near-top
        # point from below: the feet shifted by one radius along the ground ray
        above = np.where(pos[:, 2] > self.mean_height, 1.0, -1.0)
        top_foot = feet.copy()
        top_foot[:, :2] += (0.5 * self.mean_width * above)[:, None] * ray
        a = np.einsum("nij,nj->ni", rot, top_foot - pos)  # camera coordinates
        b = rot[:, :, 2]  # camera coordinates of the world up axis
        dv = box[:, 1] - intr.cy
        # v(top) = cy + f (a_y + H b_y) / (a_z + H b_z), solved for H
        denom = dv * b[:, 2] - intr.focal * b[:, 1]
        with np.errstate(divide="ignore", invalid="ignore"):
            height = (intr.focal * a[:, 1] - dv * a[:, 2]) / denom
        centre = np.einsum("nij,nj->ni", rot, feet - pos) + 0.5 * height[:, None] * b
        width = box[:, 2] * centre[:, 2] / intr.focal
        return height, width
