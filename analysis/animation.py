"""Animated top-down view of a run (GIF through matplotlib's pillow writer).

The same content as :func:`analysis.topdown.plot_topdown`, over time: people at their world
positions (grey), tracked people coloured by global id with one marker shape per camera
(slightly offset per camera so co-located markers stay visible), camera footprints at the
current platform poses, and the links that delivered a message in the last ``link_window``
seconds (width by bytes). Artists are created once and updated per frame; each frame is
rendered once and handed to the pillow writer.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.animation import PillowWriter
from matplotlib.collections import LineCollection

from analysis.plots import new_figure
from analysis.topdown import (
    MARKERS,
    RunView,
    extent,
    footprint,
    id_colors,
    load_run_view,
    marker_offset,
    poses_at,
)


def _slices(times: np.ndarray, frame_times: np.ndarray, tol: float) -> list[slice]:
    """Row ranges of a time-sorted table nearest to each frame time (within ``tol``)."""
    lo = np.searchsorted(times, frame_times - tol, side="left")
    hi = np.searchsorted(times, frame_times + tol, side="right")
    return [slice(a, b) for a, b in zip(lo, hi, strict=True)]


def _nearest(values: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Element of sorted ``values`` nearest to each target."""
    idx = np.clip(np.searchsorted(values, targets), 1, len(values) - 1) if len(values) > 1 else None
    if idx is None:
        return np.full(len(targets), values[0])
    left, right = values[idx - 1], values[idx]
    return np.where(np.abs(targets - left) <= np.abs(right - targets), left, right)


def _frame_times(view: RunView, max_frames: int) -> np.ndarray:
    source = view.placed["time"] if len(view.placed) else view.world.get("time", pd.Series([0.0]))
    times = np.unique(source.to_numpy(float))
    if len(times) == 0:
        times = np.zeros(1)
    return times[np.linspace(0, len(times) - 1, min(max_frames, len(times))).astype(int)]


def _link_segments(links: pd.DataFrame, poses: pd.DataFrame) -> tuple[list, list]:
    if len(links) == 0:
        return [], []
    pairs = links.groupby(["src", "dst"])["bytes"].sum()
    top = float(pairs.max())
    segs, widths = [], []
    for (src, dst), nbytes in pairs.items():
        if src in poses.index and dst in poses.index:
            a, b = poses.loc[src], poses.loc[dst]
            segs.append([(a["x"], a["y"]), (b["x"], b["y"])])
            widths.append(0.5 + 2.5 * nbytes / top)
    return segs, widths


def animate_topdown(
    run_dir: str | Path,
    out: str | Path,
    *,
    fps: float = 10.0,
    max_frames: int = 150,
    link_window: float = 1.0,
    max_range: float = 60.0,
    dpi: int = 90,
) -> Path:
    """Write the animated top-down view of a run as a GIF.

    Parameters
    ----------
    run_dir : str or Path
        A run folder.
    out : str or Path
        Output path; the suffix is replaced by ``.gif``.
    fps : float
        Frames per second of the GIF.
    max_frames : int
        Frames at most; the run's time steps are evenly subsampled.
    link_window : float
        A link is drawn if a message was delivered over it in the last ``link_window`` s.
    max_range : float
        Footprint cap, metres.
    dpi : int
        Resolution of the frames (dots per inch of the 6.6 x 5 in figure).

    Returns
    -------
    Path
    """
    view = load_run_view(run_dir)
    times = _frame_times(view, max_frames)
    placed = view.placed.sort_values("time", kind="stable").reset_index(drop=True)
    world = view.world.sort_values("time", kind="stable").reset_index(drop=True)
    links = view.links.sort_values("delivered_at", kind="stable").reset_index(drop=True)
    placed_at = _slices(placed["time"].to_numpy(float), times, 1e-9) if len(placed) else None
    world_at = None
    if len(world):
        wt = world["time"].to_numpy(float)
        world_at = _slices(wt, _nearest(np.unique(wt), times), 1e-9)
    colors = id_colors(placed["global_id"].to_numpy()) if len(placed) else {}
    fig, ax = new_figure(6.6, 5.0)
    x0, x1, y0, y1 = extent(view)
    spread = 0.012 * max(x1 - x0, y1 - y0)
    if view.region:
        rx0, ry0, rx1, ry1 = view.region
        ax.plot([rx0, rx1, rx1, rx0, rx0], [ry0, ry0, ry1, ry1, ry0], "--", color="0.4", lw=0.8)
    feet, outlines, sensors = [], [], []
    for k, cam in enumerate(view.cameras):
        color = f"C{k % 10}"
        feet.append(ax.fill([], [], color=color, alpha=0.06, linewidth=0)[0])
        outlines.append(ax.plot([], [], color=color, linewidth=0.8, alpha=0.7)[0])
        sensors.append(
            ax.plot(
                [],
                [],
                marker=MARKERS[k % len(MARKERS)],
                color="black",
                markersize=8,
                markerfacecolor=color,
                linestyle="none",
                label=cam.sensor,
            )[0]
        )
    link_art = LineCollection([], colors="0.2", alpha=0.6, zorder=1)
    ax.add_collection(link_art)
    people = ax.scatter([], [], s=60, color="0.85", edgecolors="0.6", zorder=2)
    tracked = [
        ax.scatter(
            [],
            [],
            s=22,
            marker=MARKERS[k % len(MARKERS)],
            edgecolors="black",
            linewidths=0.3,
            zorder=3,
        )
        for k in range(len(view.cameras))
    ]
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    fig.legend(fontsize=6, loc="outside right upper", title="camera", title_fontsize=6)
    title = ax.set_title("", fontsize=9)

    def draw(i: int) -> None:
        t = float(times[i])
        poses = poses_at(view.platforms, t)
        for k, cam in enumerate(view.cameras):
            if cam.sensor in poses.index:
                p = poses.loc[cam.sensor]
                yaw = np.radians(p["yaw"])  # platforms.parquet angles are degrees
                poly = footprint(p["x"], p["y"], p["z"], yaw, cam, max_range)
                feet[k].set_xy(poly)
                outlines[k].set_data(*np.vstack([poly, poly[:1]]).T)
                sensors[k].set_data([p["x"]], [p["y"]])
        lo, hi = np.searchsorted(
            links["delivered_at"].to_numpy(float), [t - link_window, t], side="right"
        )
        segs, widths = _link_segments(links.iloc[lo:hi], poses)
        link_art.set_segments(segs)
        link_art.set_linewidths(widths)
        if world_at is not None:
            now = world.iloc[world_at[i]]
            people.set_offsets(now[["x", "y"]].to_numpy(float).reshape(-1, 2))
        if placed_at is not None:
            rows = placed.iloc[placed_at[i]]
            for k, cam in enumerate(view.cameras):
                part = rows[rows["camera"] == cam.sensor]
                dx, dy = marker_offset(k, len(view.cameras), spread)
                xy = part[["x", "y"]].to_numpy(float).reshape(-1, 2)
                tracked[k].set_offsets(xy + np.array([dx, dy]))
                tracked[k].set_facecolors([colors[int(g)] for g in part["global_id"]])
        title.set_text(f"t = {t:6.1f} s   (colour = global id, shape = camera)")
        if i == 0:
            fig.canvas.draw()
            fig.set_layout_engine("none")  # freeze the layout after the first frame

    path = Path(out).with_suffix(".gif")
    path.parent.mkdir(parents=True, exist_ok=True)
    writer = PillowWriter(fps=fps)
    with writer.saving(fig, str(path), dpi):  # one render per frame (FuncAnimation does three)
        for i in range(len(times)):
            draw(i)
            writer.grab_frame()
    return path
