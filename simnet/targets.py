"""Where a command may write: checking an output target before any work, and claiming it.

Every command that writes (``run``, ``sweep``, ``report``, ``render``, ``plot``,
``eval --output``) checks its target here first, so one rule holds everywhere:

- the target may be **absent** (or an empty folder); its missing parent folders are
  created when the output is written;
- it may be an **earlier output of the same kind** (a run folder recognised by its
  ``manifest.json`` and ``scenario.yaml``, a sweep folder by its ``results.sqlite``, a
  report folder by its ``report.md``, a video folder holding only videos, an image file),
  which is replaced only with ``--overwrite`` (a sweep folder is resumed instead, and the
  derived outputs at their default place inside a run or sweep folder are regenerated);
- **anything else** — a file where a folder is expected, a folder holding other files, a
  device, a FIFO, a symbolic link, the current folder or one of its ancestors, a path
  under a file, a place that cannot be written — is refused with one line (exit 2),
  before anything is simulated or written.

:func:`claim` also takes an exclusive lock beside the target (``.<name>.lock``, removed
on release) so that two runs into one target cannot both succeed, checks that the parent
can be written by creating that lock file, and removes the hidden temporary folders
(``.<name>.tmp-*``, ``.<name>.old-*``, ``.<name>.spool-*``) left by a run that was killed
while writing.
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import shutil
import stat
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from simnet.errors import InputError
from simnet.yamlsource import file_type


@dataclass(frozen=True)
class Kind:
    """A kind of output.

    Attributes
    ----------
    noun : str
        ``run folder``, ``sweep folder``, … (for messages).
    folder : bool
        A folder (True) or a single file (False).
    markers : tuple of str
        Files that together identify an earlier output of this kind (folders).
    suffixes : tuple of str
        For folders with no marker: every entry must end in one of these; for files, the
        suffixes an earlier output of this kind has.
    resumable : bool
        An earlier output is continued, not replaced (sweep folders).
    alt_markers : tuple of str
        Any one of these files also identifies an output of this kind (a sweep folder
        whose driver has only taken its lock).
    """

    noun: str
    folder: bool = True
    markers: tuple[str, ...] = ()
    suffixes: tuple[str, ...] = ()
    resumable: bool = False
    alt_markers: tuple[str, ...] = ()


RUN = Kind("run folder", markers=("manifest.json", "scenario.yaml"))
SWEEP = Kind("sweep folder", markers=("results.sqlite",), resumable=True, alt_markers=(".lock",))
REPORT = Kind("report folder", markers=("report.md",))
VIDEO = Kind("video folder", suffixes=(".mp4", ".avi"))
IMAGE = Kind("figure file", folder=False, suffixes=(".png", ".pdf"))
TABLE = Kind("metrics file", folder=False, suffixes=(".csv", ".json"))
WEIGHTS = Kind("weights file", folder=False, suffixes=(".pt", ".pth"))
FEATURES = Kind("feature file", folder=False, suffixes=(".parquet",))
STUDY = Kind("study folder", markers=("report.md",), resumable=True, alt_markers=("runs",))


@dataclass(frozen=True)
class Target:
    """A checked target: ``state`` is ``absent``, ``replace`` or ``resume``."""

    path: Path
    kind: Kind
    state: str


def user_dir_mode() -> int:
    """Permission bits of a new folder under the user's umask (``0o777 & ~umask``)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return 0o777 & ~mask


def _refuse(path: Path, why: str, key: str) -> InputError:
    shown = str(path) if str(path) else "''"
    return InputError(f"{shown}: {why}", key=key)


def _nearest_existing(path: Path) -> Path:
    for parent in path.parents:
        if os.path.lexists(parent):
            return parent
    return Path("/")


def _check_place(path: Path, key: str) -> None:
    """``path`` is not the current folder or an ancestor, and its parent can be written."""
    if str(path) in ("", "."):
        raise _refuse(path, "is the current folder; give a new folder name", key)
    absolute = Path(os.path.abspath(path))
    cwd = Path.cwd()
    if absolute == cwd or absolute in cwd.parents:
        raise _refuse(path, "is the current folder or one of its parents", key)
    if absolute == Path(absolute.anchor):
        raise _refuse(path, "is the root folder", key)
    if os.path.lexists(absolute.parent):
        anchor = absolute.parent
        if not anchor.is_dir():
            raise _refuse(path, f"is under {file_type(anchor.lstat().st_mode)} ({anchor})", key)
    else:
        anchor = _nearest_existing(absolute)
        if not anchor.is_dir():
            raise _refuse(path, f"is under {file_type(anchor.lstat().st_mode)} ({anchor})", key)
    if not os.access(anchor, os.W_OK | os.X_OK):
        raise _refuse(path, f"cannot write in {anchor} (permission denied)", key)
    _probe(anchor, path, key)


def _probe(folder: Path, path: Path, key: str) -> None:
    """Create (and at once delete) a file in ``folder``: read-only mounts, ``/proc`` and the
    like are found here, before any work, not after a whole simulation."""
    try:
        with tempfile.TemporaryFile(dir=folder, prefix=".simnet-probe-"):
            pass
    except OSError as exc:
        why = exc.strerror or str(exc)
        raise _refuse(path, f"cannot write in {folder} ({why})", key) from None


def _is_kind(path: Path, kind: Kind) -> bool:
    """``path`` (an existing folder or file) is an earlier output of ``kind``."""
    if not kind.folder:
        return path.suffix in kind.suffixes
    if any((path / m).exists() for m in kind.alt_markers):
        return True
    if kind.markers:
        return all((path / m).is_file() for m in kind.markers)
    entries = list(path.iterdir())
    return bool(entries) and all(e.is_file() and e.suffix in kind.suffixes for e in entries)


def check(
    path: str | Path,
    kind: Kind,
    *,
    overwrite: bool = False,
    key: str = "--out",
    default: bool = False,
) -> Target:
    """Check that ``kind`` may be written at ``path``; nothing is left behind.

    Parameters
    ----------
    path : str or Path
        The target.
    kind : Kind
        What will be written there.
    overwrite : bool
        Replace an earlier output of the same kind (``--overwrite``).
    key : str
        The option named in messages.
    default : bool
        ``path`` is the command's default place for a derived output (a report, videos,
        figures inside a run or sweep folder): an earlier output there is regenerated.

    Raises
    ------
    InputError
        The target is anything but absent or an earlier output of ``kind`` (see the
        module docstring), or cannot be written.
    """
    path = Path(path)
    _check_place(path, key)
    if not os.path.lexists(path):
        return Target(path, kind, "absent")
    mode = path.lstat().st_mode
    if stat.S_ISLNK(mode):
        raise _refuse(path, "is a symbolic link; give the real path or a new name", key)
    if kind.folder and not stat.S_ISDIR(mode):
        raise _refuse(path, f"exists and is {file_type(mode)}, not a {kind.noun}", key)
    if not kind.folder and not stat.S_ISREG(mode):
        raise _refuse(path, f"exists and is {file_type(mode)}, not a {kind.noun}", key)
    if kind.folder and not any(path.iterdir()):
        return Target(path, kind, "absent")
    if not _is_kind(path, kind):
        what = f"a folder that is not a {kind.noun}" if kind.folder else "a file"
        raise _refuse(path, f"exists and is {what}; it is left untouched (give a new path)", key)
    if kind.resumable:
        return Target(path, kind, "resume")
    if overwrite or default:
        return Target(path, kind, "replace")
    raise _refuse(path, f"holds an earlier {kind.noun}; pass --overwrite to replace it", key)


class _Lock:
    """An exclusive ``flock`` on ``.<name>.lock`` beside a target, removed on release."""

    def __init__(self, target: Path, key: str) -> None:
        self.target = target
        self.path = target.parent / f".{target.name}.lock"
        self.key = key
        self.fd: int | None = None

    def acquire(self) -> None:
        for _ in range(10):  # retry if a releasing holder unlinked the file we opened
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o600)
            except OSError as exc:
                why = exc.strerror or str(exc)
                where = self.path.parent
                raise _refuse(self.target, f"cannot write in {where} ({why})", self.key) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                os.close(fd)
                raise _refuse(
                    self.target,
                    "another simnet command is writing to it; try again later",
                    self.key,
                ) from None
            try:
                same = os.fstat(fd).st_ino == os.stat(self.path).st_ino
            except FileNotFoundError:
                same = False
            if same:
                self.fd = fd
                return
            os.close(fd)
        raise _refuse(self.path, "could not take the lock", self.key)

    def release(self) -> None:
        if self.fd is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.path)
            os.close(self.fd)
            self.fd = None


def _make_parents(path: Path, key: str) -> list[Path]:
    """Create the missing parents of ``path`` (user's umask); returns those created."""
    missing = [p for p in reversed(path.parents) if not os.path.lexists(p)]
    created: list[Path] = []
    for folder in missing:
        try:
            folder.mkdir()
        except OSError as exc:
            _remove_empty(created)
            why = exc.strerror or str(exc)
            raise _refuse(path, f"cannot create {folder} ({why})", key) from None
        created.append(folder)
    return created


def _remove_empty(folders: list[Path]) -> None:
    for folder in reversed(folders):
        with contextlib.suppress(OSError):
            folder.rmdir()


def remove_stale(target: Path) -> list[Path]:
    """Remove ``.<name>.tmp-*``, ``.<name>.old-*`` and ``.<name>.spool-*`` folders beside
    ``target`` (the latter: tables a killed run was streaming).

    Call only while holding the target's lock: no other writer then owns them.
    """
    removed = []
    parent = target.parent
    if parent.is_dir():
        for kind in ("tmp", "old", "spool"):
            for leftover in parent.glob(f".{target.name}.{kind}-*"):
                shutil.rmtree(leftover, ignore_errors=True)
                removed.append(leftover)
    return removed


@contextlib.contextmanager
def claim(
    path: str | Path, kind: Kind, *, overwrite: bool = False, key: str = "--out"
) -> Iterator[Target]:
    """Check ``path`` (:func:`check`), lock it and clean stale temporary folders.

    The check is made again once the lock is held (another command may have written
    the target meanwhile). On exit the lock is removed, and so are the parent folders
    this call created if nothing was written into them.
    """
    check(path, kind, overwrite=overwrite, key=key)
    target_path = Path(os.path.abspath(path))
    created = _make_parents(target_path, key)
    lock = _Lock(target_path, key)
    try:
        lock.acquire()
        target = check(path, kind, overwrite=overwrite, key=key)
        remove_stale(target_path)
        yield target
    finally:
        lock.release()
        _remove_empty(created)
