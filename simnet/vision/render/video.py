"""``simnet render RUN_DIR``: one annotated video per camera of a run.

Each frame ``1..n`` of a camera is drawn once: the real frame for a dataset replay whose
images are found (the virtual camera's region and time window cut from the source), else the
synthetic view of :mod:`.scene`; then the camera's tracks of that frame, boxes coloured by
global id and labelled ``global/local``; optionally the truth boxes; and a header with the
camera, frame and time. The video has exactly one picture per simulated frame.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from simnet.errors import InputError
from simnet.vision import deps
from simnet.vision.render.annotate import draw_header, draw_tracks, draw_truth
from simnet.vision.render.palette import Palette
from simnet.vision.render.runs import CameraSpec, Replay, RunFolder
from simnet.vision.render.scene import ground_background, render_view

ProgressFn = Callable[[str, int, int], None]
"""``progress(camera, done_frames, total_frames)``."""


class VideoSink:
    """A video file written frame by frame (OpenCV ``VideoWriter``).

    Parameters
    ----------
    path : Path
        Output file; the suffix picks the container (``.mp4`` or ``.avi``).
    fps : float
        Frame rate of the video.
    size : tuple of int
        ``(width, height)`` px; every frame must have it.
    codec : str
        Four-character code (``mp4v`` for .mp4, ``MJPG`` for .avi).
    """

    def __init__(self, path: Path, fps: float, size: tuple[int, int], codec: str = "mp4v") -> None:
        cv2 = deps.cv2()
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.size = (int(size[0]), int(size[1]))
        fourcc = cv2.VideoWriter_fourcc(*codec)
        self._writer = cv2.VideoWriter(str(self.path), fourcc, float(fps), self.size)
        if not self._writer.isOpened():
            raise InputError(f"OpenCV cannot write video with codec {codec!r}", file=self.path)
        self.frames = 0

    def write(self, image: np.ndarray) -> None:
        """Append one BGR frame of the configured size."""
        if (image.shape[1], image.shape[0]) != self.size:
            raise ValueError(f"frame is {image.shape[1::-1]}, video is {self.size}")
        self._writer.write(np.ascontiguousarray(image))
        self.frames += 1

    def close(self) -> None:
        """Finish the file."""
        self._writer.release()

    def __enter__(self) -> VideoSink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _by_frame(df: pd.DataFrame, camera: str) -> dict[int, pd.DataFrame]:
    rows = df[df["camera"] == camera]
    return {int(k): g for k, g in rows.groupby("frame", sort=True)}


def _boxes(df: pd.DataFrame) -> np.ndarray:
    return df[["left", "top", "width", "height"]].to_numpy(dtype=np.float64)


class _RealFrames:
    """Source frames of a dataset camera, cut to its virtual region and time window."""

    def __init__(self, replay: Replay) -> None:
        from simnet.vision.frames import open_frames

        self.replay = replay
        path = Path(replay.source)
        self.frames = open_frames(path if path.exists() else path.parent)

    def read(self, frame: int) -> np.ndarray:
        cv2 = deps.cv2()
        rep = self.replay
        image = self.frames.read(frame + rep.first - 1)
        if rep.region is not None:
            x0, y0, x1, y1 = rep.region
            image = image[y0:y1, x0:x1]
        if (image.shape[1], image.shape[0]) != rep.size:
            image = cv2.resize(image, rep.size, interpolation=cv2.INTER_AREA)
        return np.ascontiguousarray(image)


def camera_frames(
    run: RunFolder, cam: CameraSpec, truth: bool = False, final_ids: bool = False
) -> Iterator[np.ndarray]:
    """The annotated frames ``1..n`` of one camera (see the module docstring)."""
    times = run.frame_times(cam)
    tracks = _by_frame(run.table("tracks"), cam.id)
    truth_rows = _by_frame(run.table("truth"), cam.id) if truth else {}
    id_col = "final_global_id" if final_ids else "global_id"
    real = _RealFrames(run.replay(cam.index)) if cam.dataset else None
    size = (cam.intr.width, cam.intr.height)
    if real is None:
        poses = run.poses(cam, times)
        people = run.people(cam, poses)
        palette = Palette(run.seed)
        static = len({(p.x, p.y, p.z, p.yaw) for p in poses}) <= 1
        still = ground_background(poses[0], cam.intr) if static and poses else None
    for k in range(1, cam.n_frames + 1):
        if real is not None:
            img = real.read(k)
        else:
            pose = poses[k - 1]
            bg = still if still is not None else ground_background(pose, cam.intr)
            ppl = people.get(k)
            img = bg.copy() if ppl is None else render_view(ppl, pose, cam.intr, palette, bg)
        if k in truth_rows:
            draw_truth(img, _boxes(truth_rows[k]))
        if k in tracks:
            g = tracks[k]
            col = id_col if id_col in g.columns else "global_id"
            draw_tracks(img, _boxes(g), g[col].to_numpy(), g["track_id"].to_numpy())
        draw_header(img, f"{cam.id}  frame {k}  t={times[k - 1]:.2f} s")
        if (img.shape[1], img.shape[0]) != size:
            raise ValueError(f"frame {k} of {cam.id} is {img.shape[1::-1]}, expected {size}")
        yield img


def render_run(
    run_dir: str | Path,
    out_dir: str | Path | None = None,
    cameras: list[str] | None = None,
    truth: bool = False,
    final_ids: bool = False,
    codec: str = "mp4v",
    suffix: str = ".mp4",
    progress: ProgressFn | None = None,
) -> dict[str, Path]:
    """Write one annotated video per camera of a run.

    Parameters
    ----------
    run_dir : path
        The run folder.
    out_dir : path, optional
        Where the videos go (default ``RUN_DIR/video``); one ``<camera><suffix>`` each.
    cameras : list of str, optional
        Only these cameras (default all).
    truth : bool
        Also draw the ground-truth boxes (thin, white).
    final_ids : bool
        Colour by ``final_global_id`` (identity after all fusion) instead of ``global_id``.
    codec, suffix : str
        Video codec four-character code and file suffix.
    progress : callable, optional
        Called after each frame.

    Returns
    -------
    dict of str to Path
        Video file of each camera.
    """
    run = RunFolder(run_dir)
    out = Path(out_dir) if out_dir is not None else run.path / "video"
    specs = run.cameras()
    known = [c.id for c in specs]
    for name in cameras or []:
        if name not in known:
            raise InputError(
                f"no camera {name!r} in this run (cameras: {', '.join(known)})", key="camera"
            )
    written: dict[str, Path] = {}
    for cam in specs:
        if cameras and cam.id not in cameras:
            continue
        frames = camera_frames(run, cam, truth, final_ids)
        first = next(frames, None)
        size: Any = (cam.intr.width, cam.intr.height) if first is None else first.shape[1::-1]
        path = out / f"{_file_name(cam.id)}{suffix}"
        with VideoSink(path, cam.fps, size, codec) as sink:
            if first is not None:
                sink.write(first)
            for img in frames:
                sink.write(img)
                if progress is not None:
                    progress(cam.id, sink.frames, cam.n_frames)
        written[cam.id] = path
    return written


def _file_name(camera_id: str) -> str:
    """``camera_id`` if it is safe as a file name (a run written by an older simnet may
    hold ``../x``); else an InputError."""
    from simnet.configbase import check_safe_name
    from simnet.errors import InputError

    try:
        return check_safe_name(camera_id)
    except ValueError as exc:
        raise InputError(str(exc), key="sensors.id") from None
