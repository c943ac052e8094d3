"""Top-down view of a run: ground plane, camera footprints, network links, tracks by global id.

Everything comes from the run folder (``scenario.yaml``, ``platforms``, ``world``, ``truth``,
``tracks``, ``messages``):

- camera footprints: the image border's rays (pinhole, ``hfov``, image aspect, pose pitch
  and yaw, roll ignored) intersected with the ground, capped at ``max_range`` metres;
- links: sensor pairs with a delivered message (the whole run for the still image, the last
  ``link_window`` seconds in the animation, :mod:`analysis.animation`), width by bytes;
- tracks: each track box is placed at the world position of the ground-truth person it
  overlaps best in that camera frame (IoU >= 0.5; unmatched boxes, i.e. false positives, are
  not drawn), coloured by global id, one marker shape per camera. A person seen by two
  cameras under one global id shows one colour in two shapes.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml
from matplotlib.axes import Axes

from analysis.iou import iou_pairs
from analysis.plots import new_figure, save_figure

MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "h")


@dataclass(frozen=True)
class CameraModel:
    """What the footprint needs of one sensor (angles in radians, height in metres)."""

    sensor: str
    hfov: float
    aspect: float
    pitch: float


@dataclass(frozen=True)
class RunView:
    """Tables of one run, prepared for drawing."""

    cameras: list[CameraModel]
    platforms: pd.DataFrame
    world: pd.DataFrame
    placed: pd.DataFrame
    links: pd.DataFrame
    region: tuple[float, float, float, float] | None


def _cameras(scenario: dict) -> list[CameraModel]:
    out = []
    for s in scenario.get("sensors", []):
        cam = s.get("camera", {})
        pose = s.get("platform", {}).get("pose", {})
        hfov = float(cam.get("hfov", cam.get("hfov_deg", 70.0)))
        aspect = float(cam.get("height", 480)) / float(cam.get("width", 640))
        out.append(
            CameraModel(
                str(s["id"]), np.radians(hfov), aspect, np.radians(float(pose.get("pitch", 0.0)))
            )
        )
    return out


def _initial_poses(scenario: dict) -> pd.DataFrame:
    """Platform poses at t = 0 from the scenario, when ``platforms.parquet`` is empty."""
    rows = []
    for s in scenario.get("sensors", []):
        p = s.get("platform", {}).get("pose", {})
        rows.append(
            {
                "time": 0.0,
                "sensor": str(s["id"]),
                "x": float(p.get("x", 0.0)),
                "y": float(p.get("y", 0.0)),
                "z": float(p.get("z", 5.0)),
                "yaw": float(p.get("yaw", 0.0)),
            }
        )
    return pd.DataFrame(rows, columns=["time", "sensor", "x", "y", "z", "yaw"])


def place_tracks(
    truth: pd.DataFrame, tracks: pd.DataFrame, iou_threshold: float = 0.5
) -> pd.DataFrame:
    """World position of each track box, from the best-overlapping truth box of its frame.

    Parameters
    ----------
    truth : pandas.DataFrame
        Columns ``camera, frame, person_id, left, top, width, height, x, y``.
    tracks : pandas.DataFrame
        Columns ``camera, frame, time, global_id, left, top, width, height``.
    iou_threshold : float
        Minimum IoU for a placement.

    Returns
    -------
    pandas.DataFrame
        Columns ``camera, frame, time, global_id, person_id, x, y`` (metres), one row per
        placed track box.
    """
    cols = ["camera", "frame", "time", "global_id", "person_id", "x", "y"]
    if len(truth) == 0 or len(tracks) == 0:
        return pd.DataFrame(columns=cols)
    box = ["left", "top", "width", "height"]
    t = tracks[["camera", "frame", "time", "global_id", *box]].reset_index(drop=True)
    t["row"] = np.arange(len(t))
    g = truth[["camera", "frame", "person_id", "x", "y", *box]]
    pairs = t.merge(g, on=["camera", "frame"], suffixes=("", "_gt"))
    if len(pairs) == 0:
        return pd.DataFrame(columns=cols)
    iou = iou_pairs(pairs[box].to_numpy(float), pairs[[f"{c}_gt" for c in box]].to_numpy(float))
    pairs["iou"] = iou
    best = pairs[pairs["iou"] >= iou_threshold].sort_values(["row", "iou"], ascending=[True, False])
    best = best.drop_duplicates("row")
    return best[cols].reset_index(drop=True)


def _links(messages: pd.DataFrame) -> pd.DataFrame:
    cols = ["src", "dst", "delivered_at", "bytes"]
    if len(messages) == 0 or not set(cols) <= set(messages.columns):
        return pd.DataFrame(columns=cols)
    ok = messages["delivered_at"].notna()
    return messages.loc[ok, cols].reset_index(drop=True)


def _read(run_dir: Path, name: str) -> pd.DataFrame:
    path = run_dir / f"{name}.parquet"
    return pd.read_parquet(path) if path.is_file() else pd.DataFrame()


def load_run_view(run_dir: str | Path) -> RunView:
    """Read a run folder into a :class:`RunView`.

    Raises
    ------
    FileNotFoundError
        If ``scenario.yaml`` is missing.
    """
    run_dir = Path(run_dir)
    scenario = yaml.safe_load((run_dir / "scenario.yaml").read_text(encoding="utf-8")) or {}
    platforms = _read(run_dir, "platforms")
    if len(platforms) == 0:
        platforms = _initial_poses(scenario)
    truth, tracks = _read(run_dir, "truth"), _read(run_dir, "tracks")
    region = scenario.get("world", {}).get("region")
    return RunView(
        cameras=_cameras(scenario),
        platforms=platforms,
        world=_read(run_dir, "world"),
        placed=place_tracks(truth, tracks),
        links=_links(_read(run_dir, "messages")),
        region=tuple(float(v) for v in region) if region else None,
    )


def footprint(
    x: float, y: float, z: float, yaw: float, cam: CameraModel, max_range: float, n: int = 12
) -> np.ndarray:
    """Ground footprint polygon of a camera, shape (4n, 2), metres.

    Rays through the image border (``n`` samples per edge) are intersected with the ground
    plane; rays that miss it (or land farther than ``max_range``) stop at ``max_range``
    horizontal distance.
    """
    ta, tb = np.tan(cam.hfov / 2), np.tan(cam.hfov / 2) * cam.aspect
    s = np.linspace(-1, 1, n, endpoint=False)
    a = np.concatenate([s * ta, np.full(n, ta), -s * ta, np.full(n, -ta)])
    b = np.concatenate([np.full(n, -tb), s * tb, np.full(n, tb), -s * tb])
    cp, sp, cy, sy = np.cos(cam.pitch), np.sin(cam.pitch), np.cos(yaw), np.sin(yaw)
    fwd = np.array([cp * cy, cp * sy, sp])
    right = np.array([sy, -cy, 0.0])
    up = np.array([-sp * cy, -sp * sy, cp])
    rays = fwd[None] + a[:, None] * right[None] + b[:, None] * up[None]
    horiz = np.hypot(rays[:, 0], rays[:, 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        dist = np.where(rays[:, 2] < 0, z * horiz / -rays[:, 2], np.inf)
    dist = np.minimum(dist, max_range)
    unit = rays[:, :2] / horiz[:, None]
    return np.array([x, y])[None] + unit * dist[:, None]


def extent(view: RunView) -> tuple[float, float, float, float]:
    xs = [view.platforms["x"].to_numpy(float)]
    ys = [view.platforms["y"].to_numpy(float)]
    if len(view.world):
        xs.append(view.world["x"].to_numpy(float))
        ys.append(view.world["y"].to_numpy(float))
    if view.region:
        xs.append(np.array(view.region[::2]))
        ys.append(np.array(view.region[1::2]))
    x, y = np.concatenate(xs), np.concatenate(ys)
    pad = 0.05 * max(np.ptp(x), np.ptp(y), 1.0)
    return x.min() - pad, x.max() + pad, y.min() - pad, y.max() + pad


def id_colors(ids: np.ndarray) -> dict[int, tuple[float, ...]]:
    from matplotlib import colormaps

    cmap = colormaps["tab20"]
    return {int(g): cmap(k % 20) for k, g in enumerate(np.unique(ids))}


def poses_at(platforms: pd.DataFrame, t: float) -> pd.DataFrame:
    """Latest pose of each sensor at or before ``t`` (the first pose if none)."""
    p = platforms.sort_values("time", kind="stable")
    before = p[p["time"] <= t + 1e-9]
    latest = before.groupby("sensor", sort=False).tail(1)
    missing = p[~p["sensor"].isin(latest["sensor"])].groupby("sensor", sort=False).head(1)
    return pd.concat([latest, missing]).set_index("sensor")


def _draw_static(ax: Axes, view: RunView, t: float, max_range: float) -> None:
    """Region, footprints, sensors and links at time ``t``."""
    if view.region:
        x0, y0, x1, y1 = view.region
        ax.add_patch(_rect(x0, y0, x1, y1))
    poses = poses_at(view.platforms, t)
    for k, cam in enumerate(view.cameras):
        if cam.sensor not in poses.index:
            continue
        p = poses.loc[cam.sensor]
        yaw = np.radians(p["yaw"])  # platforms.parquet angles are degrees
        poly = footprint(p["x"], p["y"], p["z"], yaw, cam, max_range)
        ax.fill(poly[:, 0], poly[:, 1], color=f"C{k % 10}", alpha=0.06, linewidth=0)
        ax.plot(*np.vstack([poly, poly[:1]]).T, color=f"C{k % 10}", linewidth=0.8, alpha=0.7)
        ax.plot(
            p["x"],
            p["y"],
            marker=MARKERS[k % len(MARKERS)],
            color="black",
            markersize=8,
            markerfacecolor=f"C{k % 10}",
            linestyle="none",
            label=cam.sensor,
        )
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_aspect("equal")


def _rect(x0: float, y0: float, x1: float, y1: float):
    from matplotlib.patches import Rectangle

    return Rectangle(
        (x0, y0), x1 - x0, y1 - y0, fill=False, edgecolor="0.4", linestyle="--", linewidth=0.8
    )


def _draw_links(ax: Axes, links: pd.DataFrame, poses: pd.DataFrame) -> list:
    artists = []
    pairs = links.groupby(["src", "dst"])["bytes"].sum() if len(links) else pd.Series(dtype=float)
    top = float(pairs.max()) if len(pairs) else 1.0
    for (src, dst), nbytes in pairs.items():
        if src in poses.index and dst in poses.index:
            a, b = poses.loc[src], poses.loc[dst]
            (line,) = ax.plot(
                [a["x"], b["x"]],
                [a["y"], b["y"]],
                color="0.2",
                alpha=0.6,
                linewidth=0.5 + 2.5 * nbytes / top,
                zorder=1,
            )
            artists.append(line)
    return artists


def plot_topdown(
    run_dir: str | Path, out: str | Path, *, max_range: float = 60.0, max_points: int = 20000
) -> list[Path]:
    """Still top-down view of a whole run (PNG and PDF).

    Parameters
    ----------
    run_dir : str or Path
        A run folder.
    out : str or Path
        Output path without suffix.
    max_range : float
        Footprint cap, metres.
    max_points : int
        Track positions drawn at most (evenly subsampled).

    Returns
    -------
    list of Path
    """
    view = load_run_view(run_dir)
    x0, x1, y0, y1 = extent(view)
    fig, ax = new_figure(7.0, float(np.clip(6.0 * (y1 - y0) / (x1 - x0) + 1.5, 3.5, 9.0)))
    t0 = float(view.platforms["time"].min()) if len(view.platforms) else 0.0
    _draw_static(ax, view, t0, max_range)
    if len(view.world):
        for _, walk in view.world.groupby("person_id"):
            ax.plot(walk["x"], walk["y"], color="0.75", linewidth=0.5, zorder=0)
    _draw_links(ax, view.links, poses_at(view.platforms, t0))
    placed = view.placed.iloc[:: max(1, len(view.placed) // max_points)]
    colors = id_colors(view.placed["global_id"].to_numpy()) if len(view.placed) else {}
    for k, cam in enumerate(view.cameras):
        part = placed[placed["camera"] == cam.sensor]
        ax.scatter(
            part["x"],
            part["y"],
            s=4,
            marker=MARKERS[k % len(MARKERS)],
            linewidths=0,
            c=[colors[int(g)] for g in part["global_id"]],
            zorder=2,
        )
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    n_ids = len(colors)
    ax.set_title(
        f"run overview: people (grey), tracks by global id ({n_ids} ids), links", fontsize=10
    )
    fig.legend(fontsize=7, loc="outside lower center", ncols=max(1, min(5, len(view.cameras))))
    return save_figure(fig, out)


def marker_offset(k: int, n: int, radius: float) -> tuple[float, float]:
    """Offset of camera ``k``'s marker so markers of several cameras on one person show."""
    if n <= 1:
        return 0.0, 0.0
    angle = 2 * np.pi * k / n + np.pi / 2
    return radius * np.cos(angle), radius * np.sin(angle)
