"""Windows of consecutive frames over two row streams (ground truth and tracker rows).

The windowed metrics consume one camera's truth and track rows as a sequence of windows:
each window holds every row of a run of consecutive frames from both streams, a frame is
never split between windows, and the windows come in frame order. The rows arrive in
batches (Parquet record batches, or slices of an in-memory table) in table order; a
stream's frames must never decrease (:class:`FrameOrderError` otherwise), so a frame's rows
are contiguous. Memory: about ``rows`` buffered rows per stream plus one batch.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator

import numpy as np
import pandas as pd

WINDOW_ROWS = 1 << 13
"""Default rows per stream buffered before a window is cut (8,192: a few MB of working set
per window; larger windows save little time)."""


class FrameOrderError(ValueError):
    """A stream's frames went backwards (its rows are not in frame order)."""


class FrameBuffer:
    """The not yet consumed rows of one stream of batches, checked for frame order.

    Parameters
    ----------
    batches : iterable of DataFrame
        Batches in table order, each with an integer ``frame`` column.
    name : str
        The stream's name, for error messages.
    """

    def __init__(self, batches: Iterable[pd.DataFrame], name: str) -> None:
        self.name = name
        self._batches = iter(batches)
        self._parts: list[pd.DataFrame] = []
        self._frames: list[np.ndarray] = []
        self.rows = 0
        self.exhausted = False
        self._last: int | None = None
        self._template: pd.DataFrame | None = None

    def _read(self) -> None:
        batch = next(self._batches, None)
        if batch is None:
            self.exhausted = True
            return
        if self._template is None:
            self._template = batch.iloc[:0]
        if not len(batch):
            return
        frames = batch["frame"].to_numpy(np.int64)
        back = np.flatnonzero(np.diff(frames) < 0)
        if len(back) or (self._last is not None and frames[0] < self._last):
            at = frames[back[0] + 1] if len(back) else frames[0]
            raise FrameOrderError(
                f"{self.name}: rows are not in frame order (frame {int(at)} after a later one)"
            )
        self._last = int(frames[-1])
        self._parts.append(batch)
        self._frames.append(frames)
        self.rows += len(batch)

    def fill(self, rows: int) -> None:
        """Read batches until more than ``rows`` rows over two frames are held, or the end."""
        while not self.exhausted and (self.rows <= rows or self._distinct_frames() < 2):
            self._read()

    def _distinct_frames(self) -> int:
        if not self._frames:
            return 0
        return 1 if self._frames[0][0] == self._frames[-1][-1] else 2

    def frontier(self) -> float:
        """Every row of a frame below this is held (the last held frame may continue)."""
        if self.exhausted:
            return np.inf
        return float(self._frames[-1][-1]) if self._frames else -np.inf

    def frames(self, below: float) -> np.ndarray:
        """Distinct held frames below ``below``, ascending."""
        if not self._frames:
            return np.zeros(0, np.int64)
        f = np.unique(np.concatenate(self._frames))
        return f[f < below]

    def take(self, below: float) -> pd.DataFrame:
        """Remove and return the held rows of frames below ``below``, in table order."""
        if not self._parts:
            return self._empty()
        frames = np.concatenate(self._frames)
        n = int(np.searchsorted(frames, below, side="left"))
        rows = pd.concat(self._parts, ignore_index=True) if len(self._parts) > 1 else self._parts[0]
        rows = rows.reset_index(drop=True)
        out, rest = rows.iloc[:n], rows.iloc[n:]
        self._parts = [rest] if len(rest) else []
        self._frames = [frames[n:]] if len(rest) else []
        self.rows = len(rest)
        return out

    def _empty(self) -> pd.DataFrame:
        return self._template if self._template is not None else pd.DataFrame({"frame": []})

    @property
    def empty(self) -> bool:
        return self.rows == 0


WindowSource = Callable[[], Iterator[tuple[pd.DataFrame, pd.DataFrame]]]
"""A callable giving a fresh iterator of ``(truth rows, track rows)`` windows (so a scorer
can make two passes)."""


def frame_windows(
    truth: Iterable[pd.DataFrame],
    tracks: Iterable[pd.DataFrame],
    frames: int | None = None,
    rows: int = WINDOW_ROWS,
) -> Iterator[tuple[pd.DataFrame, pd.DataFrame]]:
    """Cut two streams of batches into windows of whole, consecutive frames.

    Parameters
    ----------
    truth, tracks : iterable of DataFrame
        Batches of each stream in table order (frames never decreasing), with ``frame``.
    frames : int, optional
        At most this many distinct frames (of either stream) per window; by default a
        window is every complete frame held once each stream holds about ``rows`` rows.
    rows : int
        Rows per stream read ahead before a window is cut.

    Yields
    ------
    (DataFrame, DataFrame)
        The truth and track rows of one window (either may be empty), in table order.

    Raises
    ------
    FrameOrderError
        If a stream's frames decrease.
    """
    for window in stream_windows({"truth": truth, "tracks": tracks}, frames, rows):
        truth_rows, track_rows = window  # two streams: a pair
        yield truth_rows, track_rows


def stream_windows(
    streams: dict[str, Iterable[pd.DataFrame]],
    frames: int | None = None,
    rows: int = WINDOW_ROWS,
) -> Iterator[tuple[pd.DataFrame, ...]]:
    """Cut several named streams of batches into windows of whole, consecutive frames.

    Parameters
    ----------
    streams : dict of str to iterable of DataFrame
        Batches of each stream in table order, with ``frame`` (names for error messages).
    frames, rows
        As for :func:`frame_windows`.

    Yields
    ------
    tuple of DataFrame
        Each stream's rows of one window, in the order of ``streams``.
    """
    buffers = [FrameBuffer(batches, name) for name, batches in streams.items()]
    while True:
        for buf in buffers:
            buf.fill(rows)
        if all(buf.exhausted and buf.empty for buf in buffers):
            return
        limit = min(buf.frontier() for buf in buffers)
        if frames is not None:
            held = np.unique(np.concatenate([buf.frames(limit) for buf in buffers]))
            if len(held) > frames:
                limit = float(held[frames])
        yield tuple(buf.take(limit) for buf in buffers)


def table_batches(table: pd.DataFrame, rows: int = WINDOW_ROWS) -> Iterator[pd.DataFrame]:
    """An in-memory table as batches of ``rows`` rows, stably sorted by frame first."""
    order = np.argsort(table["frame"].to_numpy(np.int64), kind="stable")
    if len(order) and (np.diff(order) < 0).any():
        table = table.iloc[order]
    for start in range(0, len(table), rows):
        yield table.iloc[start : start + rows]
    if not len(table):
        yield table
