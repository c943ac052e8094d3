"""Reading and writing MOTChallenge text files (``gt.txt``, ``det.txt``, results, ``seqinfo.ini``).

A MOTChallenge row is ``frame, id, left, top, width, height, conf, x, y, z``: frames are 1-based
integers, boxes are in pixels, ``conf`` is the detector score (or the ground truth's
"consider" flag), ``x, y, z`` are world coordinates or -1. Files are comma- or
whitespace-separated; blank lines and ``#`` comments are ignored.

The reader is vectorized (one ``numpy.loadtxt`` pass plus array checks); only when that fails
does it rescan the file line by line to report the first bad line precisely.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

MOT_COLUMNS: tuple[str, ...] = (
    "frame",
    "id",
    "left",
    "top",
    "width",
    "height",
    "conf",
    "x",
    "y",
    "z",
)
"""Names of the ten MOTChallenge columns, in file order."""

N_COLS = len(MOT_COLUMNS)


class MotFormatError(ValueError):
    """A malformed MOTChallenge file.

    Attributes
    ----------
    file : str
        Path of the file at fault.
    line : int or None
        1-based line number, where known.
    field : str or None
        Column or key name, where known (e.g. ``"width"``, ``"seqLength"``).
    reason : str
        What is wrong, without the location prefix.
    """

    def __init__(
        self, reason: str, file: str | Path, line: int | None = None, field: str | None = None
    ) -> None:
        self.file = str(file)
        self.line = line
        self.field = field
        self.reason = reason
        where = Path(self.file).name if line is None else f"{Path(self.file).name}:{line}"
        super().__init__(f"{where}: {reason}")


def _column_label(index: int) -> str:
    """``column 5 (width)`` for 0-based column ``index``."""
    return f"column {index + 1} ({MOT_COLUMNS[index]})"


def _check_values(row: np.ndarray, fields: list[str]) -> tuple[int, str] | None:
    """First invalid value of one parsed row as ``(column index, reason)``, or None.

    Parameters
    ----------
    row : ndarray, shape (10,), float64
        The parsed row (padded).
    fields : list of str
        The row's fields as written in the file, quoted in messages.
    """
    for col in range(6):
        if not np.isfinite(row[col]):
            return col, f"must be a finite number (got {fields[col]})"
    if row[0] != np.floor(row[0]):
        return 0, f"must be an integer (got {fields[0]})"
    if row[0] < 1:
        return 0, f"must be >= 1 (got {fields[0]})"
    if row[1] != np.floor(row[1]):
        return 1, f"must be an integer (got {fields[1]})"
    for col in (4, 5):
        if row[col] < 0:
            return col, f"must be >= 0 (got {fields[col]})"
    return None


def _split_line(text: str) -> list[str]:
    """Fields of one data line, comma- or whitespace-separated, trailing separator ignored."""
    text = text.strip()
    if "," in text:
        parts = [p.strip() for p in text.split(",")]
        if parts and parts[-1] == "":
            parts = parts[:-1]
        return parts
    return text.split()


def _scan(path: Path, lines: list[str], min_cols: int) -> np.ndarray:
    """Slow, exact path: parse line by line, raising on the first bad line.

    Returns the parsed rows when every line is valid (e.g. rows with differing but
    admissible column counts, which the fast path rejects).
    """
    rows: list[np.ndarray] = []
    for number, raw in enumerate(lines, start=1):
        text = raw.split("#", 1)[0]
        if not text.strip():
            continue
        fields = _split_line(text)
        if not (min_cols <= len(fields) <= N_COLS):
            raise MotFormatError(
                f"expected {min_cols} to {N_COLS} columns, got {len(fields)}", path, number
            )
        values = np.full(N_COLS, -1.0)
        for col, field in enumerate(fields):
            try:
                values[col] = float(field)
            except ValueError:
                raise MotFormatError(
                    f"{_column_label(col)}: not a number (got {field!r})",
                    path,
                    number,
                    MOT_COLUMNS[col],
                ) from None
        bad = _check_values(values, fields)
        if bad is not None:
            col, reason = bad
            raise MotFormatError(f"{_column_label(col)}: {reason}", path, number, MOT_COLUMNS[col])
        rows.append(values)
    if not rows:
        return np.zeros((0, N_COLS))
    return np.vstack(rows)


def _valid_mask(data: np.ndarray) -> bool:
    """Whether every row of a parsed (n, 10) array passes the value checks."""
    head = data[:, :6]
    if not np.isfinite(head).all():
        return False
    frames, ids = data[:, 0], data[:, 1]
    ok = (frames >= 1) & (frames == np.floor(frames)) & (ids == np.floor(ids))
    ok &= (data[:, 4] >= 0) & (data[:, 5] >= 0)
    return bool(ok.all())


def parse_mot_text(text: str, path: str | Path = "<string>", *, min_cols: int = 6) -> np.ndarray:
    """Parse MOTChallenge rows from a string; see :func:`read_mot_file`."""
    path = Path(path)
    if not 6 <= min_cols <= N_COLS:
        raise ValueError(f"min_cols must be in 6..{N_COLS}, got {min_cols}")
    if not text.strip():
        return np.zeros((0, N_COLS))
    delimiter = "," if "," in text else None
    try:
        data = np.loadtxt(
            text.splitlines(), delimiter=delimiter, comments="#", ndmin=2, dtype=np.float64
        )
    except ValueError:
        data = None
    if data is not None and data.shape[0] > 0 and min_cols <= data.shape[1] <= N_COLS:
        if data.shape[1] < N_COLS:
            pad = np.full((data.shape[0], N_COLS - data.shape[1]), -1.0)
            data = np.hstack([data, pad])
        if _valid_mask(data):
            return np.ascontiguousarray(data)
    return _scan(path, text.splitlines(), min_cols)


def read_mot_file(path: str | Path, *, min_cols: int = 6) -> np.ndarray:
    """Read a MOTChallenge text file with strict validation.

    Parameters
    ----------
    path : str or Path
        A ``gt.txt``, ``det.txt`` or tracker result file.
    min_cols : int
        Fewest columns a row may have (6 = ``frame, id, left, top, width, height``).

    Returns
    -------
    ndarray, shape (n, 10), float64
        ``frame, id, left, top, width, height, conf, x, y, z`` in file order; missing trailing
        columns are filled with -1. An empty file gives shape (0, 10).

    Raises
    ------
    MotFormatError
        On a wrong column count, a non-numeric or non-finite field, a negative width or
        height, a non-integer frame or id, or a frame below 1; the message names the file,
        the 1-based line and the column, e.g.
        ``det.txt:17: column 5 (width): must be >= 0 (got -3.2)``.
    FileNotFoundError
        If ``path`` does not exist.
    """
    path = Path(path)
    text = path.read_text(encoding="utf-8", errors="replace")
    return parse_mot_text(text, path, min_cols=min_cols)


def data_line_numbers(path: str | Path) -> np.ndarray:
    """1-based line number of each data row of a MOTChallenge file, in file order.

    Row ``k`` of :func:`read_mot_file`'s result was read from line ``data_line_numbers(p)[k]``
    (blank and comment lines are skipped the same way).

    Returns
    -------
    ndarray, shape (n,), int64
    """
    lines = Path(path).read_text(encoding="utf-8", errors="replace").splitlines()
    return np.array(
        [k for k, raw in enumerate(lines, start=1) if raw.split("#", 1)[0].strip()],
        dtype=np.int64,
    )


def write_mot_file(path: str | Path, rows: np.ndarray) -> None:
    """Write MOTChallenge rows as comma-separated text.

    Parameters
    ----------
    path : str or Path
        Output file (parent folders are created).
    rows : array_like, shape (n, k), 6 <= k <= 10
        ``frame, id, left, top, width, height[, conf, x, y, z]``; missing columns are written
        as ``1`` for ``conf`` and ``-1`` for ``x, y, z``. Frame and id are written as integers,
        the rest with 10 significant digits.
    """
    data = np.asarray(rows, dtype=np.float64)
    if data.size == 0:
        data = data.reshape(0, N_COLS)
    if data.ndim != 2 or not (6 <= data.shape[1] <= N_COLS):
        raise ValueError(f"rows must have shape (n, 6..10), got {data.shape}")
    if data.shape[1] < N_COLS:
        fill = np.full((len(data), N_COLS - data.shape[1]), -1.0)
        if data.shape[1] <= 6:
            fill[:, 0] = 1.0
        data = np.hstack([data, fill])
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fmt = ["%d", "%d"] + ["%.10g"] * (N_COLS - 2)
    with path.open("w", encoding="utf-8") as handle:
        np.savetxt(handle, data, fmt=fmt, delimiter=",")


_SECTION = re.compile(r"^\[(?P<name>[^\]]+)\]$")
_INT_KEYS = ("seqLength", "imWidth", "imHeight")
_FLOAT_KEYS = ("frameRate",)


def _typed_value(key: str, value: str, path: Path, line: int) -> str | int | float:
    """Convert the numeric ``seqinfo.ini`` keys, validating them."""
    if key in _INT_KEYS:
        try:
            number = int(value)
        except ValueError:
            raise MotFormatError(
                f"{key}: must be an integer (got {value!r})", path, line, key
            ) from None
        if number < 1:
            raise MotFormatError(f"{key}: must be >= 1 (got {number})", path, line, key)
        return number
    if key in _FLOAT_KEYS:
        try:
            rate = float(value)
        except ValueError:
            raise MotFormatError(
                f"{key}: must be a number (got {value!r})", path, line, key
            ) from None
        if not rate > 0 or not np.isfinite(rate):
            raise MotFormatError(f"{key}: must be > 0 (got {value})", path, line, key)
        return rate
    return value


def read_seqinfo(path: str | Path) -> dict[str, str | int | float]:
    """Read the ``[Sequence]`` section of a MOTChallenge ``seqinfo.ini``.

    Parameters
    ----------
    path : str or Path
        The ``seqinfo.ini`` file.

    Returns
    -------
    dict
        Keys as spelled in the file; ``seqLength``, ``imWidth``, ``imHeight`` as int,
        ``frameRate`` (frames per second) as float, the rest as str.

    Raises
    ------
    MotFormatError
        On a line that is neither a section header nor ``key=value``, a duplicate key, a
        missing ``[Sequence]`` section or ``seqLength``, or an invalid number; the message names
        the file, the line and the key.
    """
    path = Path(path)
    info: dict[str, str | int | float] = {}
    section: str | None = None
    seen_sequence = False
    for number, raw in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        text = raw.strip()
        if not text or text.startswith(("#", ";")):
            continue
        header = _SECTION.match(text)
        if header:
            section = header.group("name").strip()
            seen_sequence |= section == "Sequence"
            continue
        if "=" not in text:
            raise MotFormatError(f"expected 'key=value', got {text!r}", path, number)
        if section is None:
            raise MotFormatError("key outside of any [section]", path, number)
        key, value = (part.strip() for part in text.split("=", 1))
        if section != "Sequence":
            continue
        if not key:
            raise MotFormatError("empty key", path, number)
        if key in info:
            raise MotFormatError(f"{key}: duplicate key", path, number, key)
        info[key] = _typed_value(key, value, path, number)
    if not seen_sequence:
        raise MotFormatError("missing [Sequence] section", path)
    if "seqLength" not in info:
        raise MotFormatError("seqLength: missing key in [Sequence]", path, field="seqLength")
    return info
