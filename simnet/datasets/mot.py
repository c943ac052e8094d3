"""MOTChallenge sequence folders (MOT15/16/17): ``seqinfo.ini``, ``gt/gt.txt``, ``det/det.txt``.

Column semantics by flavour (``frame, id, left, top, width, height`` always first):

- **MOT15**: ``conf, x, y, z`` — in ground truth ``conf`` is the "consider" flag and
  ``x, y, z`` are world coordinates where known (all three -1 otherwise).
- **MOT16/MOT17**: ground truth ``flag, class, visibility``; the official evaluation keeps
  rows with ``flag != 0`` and class 1 (pedestrian) and ignores the distractor classes
  2 (person on vehicle), 7 (static person), 8 (distractor) and 12 (reflection).

As in TrackEval, ground truth with ``flag == 0`` is not scored in any flavour: such rows and
the distractors go to :attr:`Sequence.ignored`, the rest to :attr:`Sequence.gt`. Detection
files have the detector score in column 7.

Text is parsed by :func:`analysis.motio.read_mot_file`; its :class:`MotFormatError` is
re-raised as :class:`simnet.errors.InputError` naming the file, line and column.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Literal

import numpy as np

from analysis.motio import MotFormatError, read_mot_file, read_seqinfo
from simnet.datasets.tables import BoxTable, Sequence
from simnet.errors import InputError

Flavour = Literal["mot15", "mot16", "mot17"]
PEDESTRIAN = 1
DISTRACTORS = (2, 7, 8, 12)


def input_error(err: MotFormatError) -> InputError:
    """The :class:`InputError` equivalent of a MOTChallenge parse error."""
    return InputError(err.reason, file=err.file, line=err.line, key=err.field)


def guess_flavour(path: Path) -> Flavour:
    """``mot16``/``mot17`` if a path component names them (``MOT17-02-FRCNN``), else mot15."""
    for part in reversed(Path(path).resolve().parts):
        m = re.search(r"mot[-_]?(1[5-7])", part, flags=re.IGNORECASE)
        if m:
            return f"mot{m.group(1)}"  # type: ignore[return-value]
    return "mot15"


def data_line_numbers(path: Path) -> np.ndarray:
    """1-based line numbers of the data rows of a MOT text file (no blanks or comments)."""
    lines = Path(path).read_text(encoding="utf-8", errors="replace").splitlines()
    return np.array(
        [i for i, raw in enumerate(lines, start=1) if raw.split("#", 1)[0].strip()],
        dtype=np.int64,
    )


def read_rows(path: Path, min_cols: int = 6) -> np.ndarray:
    """:func:`read_mot_file` with errors as :class:`InputError`."""
    try:
        return read_mot_file(path, min_cols=min_cols)
    except MotFormatError as err:
        raise input_error(err) from None


def _fail_at(path: Path, row: int, key: str, message: str) -> InputError:
    lines = data_line_numbers(path)
    line = int(lines[row]) if row < len(lines) else None
    return InputError(message, file=path, line=line, key=key)


def _check_frames(path: Path, data: np.ndarray, n_frames: int) -> None:
    bad = np.flatnonzero(data[:, 0] > n_frames)
    if len(bad):
        f = int(data[bad[0], 0])
        raise _fail_at(path, int(bad[0]), "frame", f"frame {f} beyond seqLength={n_frames}")


def gt_table(path: Path, flavour: Flavour, n_frames: int) -> tuple[BoxTable, BoxTable]:
    """Read a ``gt.txt``: ``(kept, ignored)`` tables (see the module docstring)."""
    data = read_rows(path)
    if len(data) == 0:
        raise InputError("no ground-truth rows (empty file)", file=path)
    _check_frames(path, data, n_frames)
    ids = data[:, 1].astype(np.int64)
    bad = np.flatnonzero(ids < 1)
    if len(bad):
        raise _fail_at(path, int(bad[0]), "id", f"ground-truth id must be >= 1, got {ids[bad[0]]}")
    flag = data[:, 6]
    xy = np.full((len(data), 2), np.nan)
    vis = np.full(len(data), np.nan)
    if flavour == "mot15":
        known = ~((data[:, 7] == -1) & (data[:, 8] == -1) & (data[:, 9] == -1))
        xy[known] = data[known, 7:9]
        keep = flag != 0
        ignore = ~keep
    else:
        cls = data[:, 7].astype(np.int64)
        vis = data[:, 8]
        bad = np.flatnonzero((vis < 0) | (vis > 1))
        if len(bad):
            raise _fail_at(path, int(bad[0]), "visibility", f"must be in [0, 1], got {vis[bad[0]]}")
        keep = (flag != 0) & (cls == PEDESTRIAN)
        ignore = np.isin(cls, DISTRACTORS) | ((flag == 0) & (cls == PEDESTRIAN))
    rows = np.arange(len(data))
    table = BoxTable(data[:, 0], ids, data[:, 2:6], np.ones(len(data)), vis, xy, rows)
    return table.select(keep), table.select(ignore)


def det_table(path: Path, n_frames: int) -> BoxTable:
    """Read a ``det.txt``: boxes with scores (column 7), ids -1."""
    data = read_rows(path)
    _check_frames(path, data, n_frames)
    return BoxTable.build(data[:, 0], data[:, 2:6], score=data[:, 6])


def load_mot_sequence(
    folder: str | Path,
    flavour: Literal["auto", "mot15", "mot16", "mot17"] = "auto",
    name: str | None = None,
    time_offset: float = 0.0,
) -> Sequence:
    """Load one MOTChallenge sequence folder.

    Parameters
    ----------
    folder : str or Path
        Holds ``seqinfo.ini`` and ``gt/gt.txt`` and/or ``det/det.txt``.
    flavour : {"auto", "mot15", "mot16", "mot17"}
        Column semantics; ``auto`` guesses from the path (:func:`guess_flavour`).
    name : str, optional
        Camera name; default: ``seqinfo.ini``'s ``name`` or the folder name.
    time_offset : float
        Time of frame 1, s.

    Returns
    -------
    Sequence

    Raises
    ------
    InputError
        Missing ``seqinfo.ini`` (or one lacking ``frameRate``/``imWidth``/``imHeight``),
        neither ``gt.txt`` nor ``det.txt``, or a malformed file (file, line and column named).
    """
    folder = Path(folder)
    info_path = folder / "seqinfo.ini"
    if not info_path.is_file():
        raise InputError("missing seqinfo.ini (MOTChallenge sequence folder expected)", info_path)
    try:
        info = read_seqinfo(info_path)
    except MotFormatError as err:
        raise input_error(err) from None
    for key in ("frameRate", "imWidth", "imHeight"):
        if key not in info:
            raise InputError(f"missing key {key} in [Sequence]", info_path, key=key)
    fl: Flavour = guess_flavour(folder) if flavour == "auto" else flavour
    n_frames = int(info["seqLength"])
    gt_path, det_path = folder / "gt" / "gt.txt", folder / "det" / "det.txt"
    if not gt_path.is_file() and not det_path.is_file():
        raise InputError("neither gt/gt.txt nor det/det.txt found", folder)
    gt, ignored = BoxTable.empty(), BoxTable.empty()
    if gt_path.is_file():
        gt, ignored = gt_table(gt_path, fl, n_frames)
    det = det_table(det_path, n_frames) if det_path.is_file() else None
    return Sequence(
        name=name or str(info.get("name", folder.name)),
        fps=float(info["frameRate"]),
        n_frames=n_frames,
        width=int(info["imWidth"]),
        height=int(info["imHeight"]),
        gt=gt,
        det=det,
        ignored=ignored,
        time_offset=float(time_offset),
        path=str(folder),
    )
