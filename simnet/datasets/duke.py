"""DukeMTMC ground truth (``trainval.mat``), read with :mod:`scipy.io`.

The file holds a matrix ``trainData`` with one row per box and the columns
``camera, id, frame, left, top, width, height, worldX, worldY, feetX, feetY`` (cameras 1-8,
frames local to each camera's video, 60 fps, 1920 x 1080 px, world coordinates in metres).
Camera ``c``'s local frame ``f`` is global frame ``f + START_TIMES[c - 1] - 1``; the loader
puts every camera on the global clock: frame 1 of each returned sequence is global frame
``first`` of the chosen window, so all cameras are synchronised with ``time_offset = 0``.

MATLAB v7.3 (HDF5) files are not readable by scipy; re-save them with ``-v7``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import scipy.io

from simnet.datasets.tables import BoxTable, Sequence
from simnet.errors import InputError

START_TIMES = (5543, 3607, 27244, 31182, 1, 22402, 18968, 46766)
COLUMNS = (
    "camera",
    "id",
    "frame",
    "left",
    "top",
    "width",
    "height",
    "worldX",
    "worldY",
    "feetX",
    "feetY",
)
FPS = 60.0
IMAGE_SIZE = (1920, 1080)
VARIABLE = "trainData"


def write_duke_mat(path: str | Path, rows: np.ndarray) -> None:
    """Write ``rows`` (n, 11) in the ``trainval.mat`` layout (``trainData``, MATLAB v5)."""
    data = np.asarray(rows, dtype=np.float64)
    if data.ndim != 2 or data.shape[1] != len(COLUMNS):
        raise ValueError(f"rows must be (n, {len(COLUMNS)}), got {data.shape}")
    scipy.io.savemat(str(path), {VARIABLE: data}, do_compression=True)


def _read_matrix(path: Path) -> np.ndarray:
    if not path.is_file():
        raise InputError("DukeMTMC ground-truth file not found", path)
    try:
        mat = scipy.io.loadmat(str(path), variable_names=[VARIABLE])
    except NotImplementedError:
        raise InputError("MATLAB v7.3 (HDF5) file: re-save it with -v7", path) from None
    except (ValueError, OSError, scipy.io.matlab.MatReadError) as err:
        raise InputError(f"not a MATLAB file: {err}", path) from None
    if VARIABLE not in mat:
        raise InputError(f"no variable {VARIABLE!r} in the file", path, key=VARIABLE)
    data = np.asarray(mat[VARIABLE], dtype=np.float64)
    if data.ndim != 2 or data.shape[1] < 9:
        raise InputError(f"expected (n, 11) rows, got shape {data.shape}", path, key=VARIABLE)
    return data


def _validate(data: np.ndarray, path: Path) -> None:
    rules = (
        (0, lambda v: np.isin(v, np.arange(1, 9)), "must be a camera 1-8"),
        (1, lambda v: (v >= 1) & (v == np.floor(v)), "must be an integer >= 1"),
        (2, lambda v: (v >= 1) & (v == np.floor(v)), "must be an integer >= 1"),
        (5, lambda v: v >= 0, "must be >= 0"),
        (6, lambda v: v >= 0, "must be >= 0"),
    )
    finite = np.isfinite(data[:, :7]).all(axis=1)
    if not finite.all():
        i = int(np.flatnonzero(~finite)[0])
        raise InputError("non-finite value", path, key=f"{VARIABLE}[row {i + 1}]")
    for col, ok, rule in rules:
        bad = np.flatnonzero(~ok(data[:, col]))
        if len(bad):
            i = int(bad[0])
            key = f"{VARIABLE}[row {i + 1}].{COLUMNS[col]}"
            raise InputError(f"{rule}, got {data[i, col]:g}", path, key=key)


def read_duke_mat(
    path: str | Path,
    cameras: list[int] | None = None,
    frames: tuple[int, int] | None = None,
) -> dict[str, Sequence]:
    """Load DukeMTMC ground truth, one synchronised sequence per camera.

    Parameters
    ----------
    path : str or Path
        ``trainval.mat`` (or a file in its layout).
    cameras : list of int, optional
        Cameras to keep (1-8); default all present.
    frames : (first, last), optional
        Global frame window; default the span of the kept rows.

    Returns
    -------
    dict of str to Sequence
        Keyed ``camera1`` … ``camera8``.
    """
    path = Path(path)
    data = _read_matrix(path)
    _validate(data, path)
    cam = data[:, 0].astype(np.int64)
    glob = data[:, 2].astype(np.int64) + np.asarray(START_TIMES)[cam - 1] - 1
    keep = np.ones(len(data), bool) if cameras is None else np.isin(cam, cameras)
    if frames is not None:
        keep &= (glob >= frames[0]) & (glob <= frames[1])
    if not keep.any():
        raise InputError("no rows in the chosen cameras and frames", path)
    first, last = frames if frames is not None else (int(glob[keep].min()), int(glob[keep].max()))
    out: dict[str, Sequence] = {}
    for c in sorted(set(cam[keep].tolist())):
        rows = np.flatnonzero(keep & (cam == c))
        table = BoxTable(
            glob[rows] - first + 1,
            data[rows, 1],
            data[rows, 3:7],
            np.ones(len(rows)),
            np.full(len(rows), np.nan),
            data[rows, 7:9],
            rows,
        )
        out[f"camera{c}"] = Sequence(
            name=f"camera{c}",
            fps=FPS,
            n_frames=last - first + 1,
            width=IMAGE_SIZE[0],
            height=IMAGE_SIZE[1],
            gt=table,
            path=str(path),
        )
    return out
