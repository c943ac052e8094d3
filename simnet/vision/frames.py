"""Frames of a recorded camera: MOTChallenge image folders and video files, read with OpenCV.

Frame numbers are 1-based as in MOTChallenge text files: frame ``k`` is image ``k`` of an
image folder (``img1/000001.jpg`` …) and picture ``k - 1`` of a video. Images are
``(height, width, 3) uint8`` in OpenCV's BGR channel order, the convention of the whole
:mod:`simnet.vision` package.
"""

from __future__ import annotations

import configparser
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np

from simnet.errors import InputError
from simnet.vision import deps

VIDEO_SUFFIXES: tuple[str, ...] = (".mp4", ".avi", ".mkv", ".mov", ".webm")


class FrameReadError(InputError):
    """A frame that cannot be read (missing file, past the end, undecodable)."""


class ImageFolderFrames:
    """Frames stored as numbered image files (MOTChallenge ``img1/``).

    Parameters
    ----------
    folder : Path
        Folder with ``%06d<ext>`` images.
    ext : str
        Image file suffix, e.g. ``.jpg``.
    n_frames : int, optional
        Number of frames; counted from the folder when omitted.
    """

    def __init__(self, folder: Path, ext: str = ".jpg", n_frames: int | None = None) -> None:
        self.folder = Path(folder)
        self.ext = ext
        if n_frames is None:
            n_frames = len(list(self.folder.glob(f"*{ext}")))
        self.n_frames = int(n_frames)
        self.path = self.folder

    def read(self, frame: int) -> np.ndarray:
        """Image of ``frame`` (1-based), ``(H, W, 3) uint8`` BGR."""
        cv2 = deps.cv2()
        path = self.folder / f"{int(frame):06d}{self.ext}"
        if not path.is_file():
            raise FrameReadError(f"no image for frame {frame}", file=path)
        image = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if image is None:
            raise FrameReadError(f"cannot decode the image of frame {frame}", file=path)
        return image

    def iter_frames(self, frames: Iterable[int]) -> Iterator[tuple[int, np.ndarray]]:
        """``(frame, image)`` for each requested frame, in ascending order."""
        for k in sorted(set(int(f) for f in frames)):
            yield k, self.read(k)

    def close(self) -> None:
        """Nothing to release (kept for symmetry with :class:`VideoFrames`)."""


class VideoFrames:
    """Frames of a video file, decoded sequentially (seeking in compressed video is inexact).

    Requests in ascending order cost one decode per frame up to the last requested one
    (skipped pictures are grabbed, not decoded); a request behind the current position
    reopens the file.

    Parameters
    ----------
    path : Path
        Video file.
    """

    def __init__(self, path: Path) -> None:
        self.path = Path(path)
        if not self.path.is_file():
            raise FrameReadError("video file not found", file=self.path)
        self._cap: Any = None
        self._next = 1  # 1-based frame the next read() of the capture returns
        self._open()
        cv2 = deps.cv2()
        self.n_frames = int(self._cap.get(cv2.CAP_PROP_FRAME_COUNT))
        self.fps = float(self._cap.get(cv2.CAP_PROP_FPS))

    def _open(self) -> None:
        cv2 = deps.cv2()
        if self._cap is not None:
            self._cap.release()
        self._cap = cv2.VideoCapture(str(self.path))
        if not self._cap.isOpened():
            raise FrameReadError("OpenCV cannot open the video", file=self.path)
        self._next = 1

    def read(self, frame: int) -> np.ndarray:
        """Image of ``frame`` (1-based), ``(H, W, 3) uint8`` BGR."""
        frame = int(frame)
        if frame < 1:
            raise FrameReadError(f"frame numbers start at 1, got {frame}", file=self.path)
        if frame < self._next:
            self._open()
        while self._next < frame:
            if not self._cap.grab():
                raise FrameReadError(f"the video ends before frame {frame}", file=self.path)
            self._next += 1
        ok, image = self._cap.read()
        if not ok or image is None:
            raise FrameReadError(f"the video ends before frame {frame}", file=self.path)
        self._next += 1
        return image

    def iter_frames(self, frames: Iterable[int]) -> Iterator[tuple[int, np.ndarray]]:
        """``(frame, image)`` for each requested frame, in ascending order."""
        for k in sorted(set(int(f) for f in frames)):
            yield k, self.read(k)

    def close(self) -> None:
        """Release the decoder."""
        if self._cap is not None:
            self._cap.release()
            self._cap = None

    def __del__(self) -> None:
        self.close()


FrameSource = ImageFolderFrames | VideoFrames


def _seqinfo(seq_dir: Path) -> dict[str, str]:
    ini = seq_dir / "seqinfo.ini"
    if not ini.is_file():
        return {}
    parser = configparser.ConfigParser()
    parser.optionxform = str  # keep key case
    parser.read(ini, encoding="utf-8")
    return dict(parser["Sequence"]) if parser.has_section("Sequence") else {}


def open_frames(path: str | Path) -> FrameSource:
    """The frames of a sequence folder, an image folder or a video file.

    A MOTChallenge sequence folder is searched for its image folder (``imDir`` of
    ``seqinfo.ini``, default ``img1``) first, then for a video named after the folder
    (``TUD-Campus/TUD-Campus.mp4``), then for any single video in it.

    Raises
    ------
    FrameReadError
        If no frames are found (the message names the places searched).
    """
    path = Path(path)
    if path.is_file():
        return VideoFrames(path)
    if not path.is_dir():
        raise FrameReadError("no such sequence folder or video", file=path)
    info = _seqinfo(path)
    image_dir = path / info.get("imDir", "img1")
    ext = info.get("imExt", ".jpg")
    if image_dir.is_dir() and any(image_dir.glob(f"*{ext}")):
        n = int(info["seqLength"]) if "seqLength" in info else None
        return ImageFolderFrames(image_dir, ext, n)
    for suffix in VIDEO_SUFFIXES:
        named = path / f"{path.name}{suffix}"
        if named.is_file():
            return VideoFrames(named)
    videos = sorted(p for p in path.iterdir() if p.suffix.lower() in VIDEO_SUFFIXES)
    if len(videos) == 1:
        return VideoFrames(videos[0])
    raise FrameReadError(
        f"no images found: looked for {image_dir.name}/*{ext}, {path.name}.mp4/.avi and a "
        "single video file",
        file=path,
    )
