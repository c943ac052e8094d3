"""Errors for bad user input: reported as one line, exit status 2, no traceback."""

from __future__ import annotations

from pathlib import Path


class InputError(Exception):
    """Bad input from a user-supplied file or command line.

    Parameters
    ----------
    message : str
        What is wrong, e.g. ``must be greater than 0 (got 0)``.
    file : str or Path, optional
        The file at fault.
    line : int, optional
        1-based line number in ``file`` where known.
    key : str, optional
        Key path such as ``sensors[1].camera.fps``.
    """

    def __init__(
        self,
        message: str,
        file: str | Path | None = None,
        line: int | None = None,
        key: str | None = None,
    ) -> None:
        self.message = " ".join(str(message).split())  # always one line
        self.file = None if file is None else str(file)
        self.line = line
        self.key = key
        super().__init__(self.one_line())

    def one_line(self) -> str:
        """``file:line: key: message`` with absent parts left out."""
        where = ""
        if self.file is not None:
            name = Path(self.file).name
            where = name if self.line is None else f"{name}:{self.line}"
        parts = [p for p in (where, self.key, self.message) if p]
        return ": ".join(parts)
