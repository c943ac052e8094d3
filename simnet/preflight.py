"""Checks made before a run starts: its size, and every file it references.

:func:`check_budget` estimates what a scenario would cost (camera frames, walker steps,
world-table rows) from its numbers alone and refuses, with the number it would need, a
scenario that would run for days or exhaust memory. :func:`build_simulation` builds the
engine — which opens every referenced file (GraphML, edge list, ONE trace, MOTChallenge
sequence, det.txt, gt.txt, DukeMTMC ``.mat``, trajectory CSV, weights) — and reports a
problem in such a file at the scenario key that referenced it::

    scenario.yaml:21: world.sequence: det.txt:3: column 7: not a finite number

``simnet validate`` and ``simnet run`` both call them, so whatever ``run`` would reject
before simulating, ``validate`` rejects too.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from simnet.errors import InputError
from simnet.yamlsource import KeyPath, format_key

if TYPE_CHECKING:
    from simnet.engine import Simulation
    from simnet.scenario import LoadedScenario, Scenario

MAX_FRAMES = 20_000_000
"""Most camera frames in one run (all cameras)."""
MAX_PEOPLE = 100_000
"""Most people present at once in a synthetic world."""
MAX_WALKER_STEPS = 2_000_000_000
"""Most (person × integration step) updates of a synthetic world in one run."""
MAX_WORLD_ROWS = 100_000_000
"""Most rows of the world table (people × samples)."""


def _fmt(x: float) -> str:
    return f"{x:.3g}" if abs(x) >= 1e6 else f"{x:g}"


def budget_problem(sc: Scenario) -> tuple[KeyPath, str] | None:
    """The first size of ``sc`` over its bound, as (key path, message); None if all fit."""
    frames = 0.0
    for sensor in sc.sensors:
        camera = getattr(sensor, "camera", None)
        frames += sc.duration * float(getattr(camera, "fps", 0.0) or 0.0)
    if frames > MAX_FRAMES:
        return ("duration",), (
            f"{_fmt(sc.duration)} s of {len(sc.sensors)} camera(s) is {_fmt(frames)} frames; "
            f"at most {_fmt(MAX_FRAMES)} frames per run (shorten duration or lower fps)"
        )
    world = sc.world
    people_key = "n_walkers" if hasattr(world, "n_walkers") else "max_people"
    people = getattr(world, people_key, None)
    dt = getattr(world, "dt", None)
    if people is None or dt is None:
        return None
    if people > MAX_PEOPLE:
        return ("world", people_key), f"{people} people: at most {MAX_PEOPLE} per run"
    steps = people * sc.duration / dt
    if steps > MAX_WALKER_STEPS:
        return ("world", people_key), (
            f"{people} people × {_fmt(sc.duration)} s / {dt:g} s steps is {_fmt(steps)} updates; "
            f"at most {_fmt(MAX_WALKER_STEPS)} per run"
        )
    rows = people * sc.duration * sc.output.world_rate
    if rows > MAX_WORLD_ROWS:
        return ("output", "world_rate"), (
            f"{people} people × {_fmt(sc.duration)} s × {sc.output.world_rate:g} Hz is "
            f"{_fmt(rows)} world rows; at most {_fmt(MAX_WORLD_ROWS)} (lower output.world_rate)"
        )
    return None


def check_budget(loaded: LoadedScenario) -> None:
    """Raise the located :class:`InputError` of :func:`budget_problem`, if any."""
    problem = budget_problem(loaded.scenario)
    if problem is not None:
        path, message = problem
        raise _at(loaded, path, message)


def _at(loaded: LoadedScenario, path: KeyPath, message: str) -> InputError:
    src = loaded.source
    line = None if src is None else src.line_of(path)
    return InputError(message, loaded.file, line, format_key(path) or None)


def build_simulation(loaded: LoadedScenario, spool: Path | None = None) -> Simulation:
    """Build the engine of ``loaded``; a bad referenced file is reported at its scenario key.

    ``spool``, if given, is the folder the run's tables stream to while it runs.

    Raises
    ------
    InputError
        ``scenario.yaml:LINE: key.path: file.ext:LINE: what is wrong``.
    """
    from simnet.engine import Simulation

    _refuse_special_files(loaded)
    try:
        return Simulation(loaded, spool=spool)
    except InputError as exc:
        raise relocate(exc, loaded) from None
    except UnicodeDecodeError as exc:
        culprit = _undecodable_file(loaded)
        err = InputError(f"not UTF-8 text ({exc.reason})", culprit)
        raise relocate(err, loaded) from None
    except OSError as exc:
        err = InputError(exc.strerror or str(exc), exc.filename)
        raise relocate(err, loaded) from None


MAX_SCANNED = 5000
"""Most entries of referenced folders checked for FIFOs and devices."""


def _refuse_special_files(loaded: LoadedScenario) -> None:
    """A referenced FIFO or device (also inside a referenced folder) is refused: reading it
    would block forever or never end."""
    import stat

    roots = {os.path.abspath(loaded.base_dir)}
    roots.update(os.path.abspath(c) for k, c in _candidates(loaded) if k[-1:] == ("root",))
    budget = [MAX_SCANNED]
    for key, candidate in _candidates(loaded):
        if key[-1:] == ("root",) or any(
            r == candidate or r.startswith(candidate + "/") for r in roots
        ):
            continue
        try:
            mode = os.lstat(candidate).st_mode
        except OSError:
            continue
        bad = (
            candidate
            if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode) or stat.S_ISLNK(mode))
            else None
        )
        if bad is None and stat.S_ISDIR(mode):
            bad = _special_inside(candidate, 2, budget)
        if bad is not None:
            from simnet.yamlsource import file_type

            kind = file_type(os.lstat(bad).st_mode)
            shown = os.path.relpath(bad, loaded.base_dir)
            shown = bad if shown.startswith("..") else shown
            raise _at(loaded, key, f"{shown}: not a regular file ({kind})")


def _special_inside(folder: str, depth: int, budget: list[int]) -> str | None:
    """The first FIFO, device or socket under ``folder`` (``depth`` levels), if any."""
    import stat

    try:
        entries = list(os.scandir(folder))
    except OSError:
        return None
    for entry in entries:
        budget[0] -= 1
        if budget[0] < 0:
            return None
        try:
            mode = entry.stat(follow_symlinks=False).st_mode
        except OSError:
            continue
        if stat.S_ISDIR(mode):
            if depth > 0:
                found = _special_inside(entry.path, depth - 1, budget)
                if found is not None:
                    return found
        elif not (stat.S_ISREG(mode) or stat.S_ISLNK(mode)):
            return entry.path
    return None


def _string_leaves(data: Any, path: KeyPath = ()) -> list[tuple[KeyPath, str]]:
    if isinstance(data, dict):
        return [leaf for k, v in data.items() for leaf in _string_leaves(v, (*path, k))]
    if isinstance(data, list):
        return [leaf for i, v in enumerate(data) for leaf in _string_leaves(v, (*path, i))]
    return [(path, data)] if isinstance(data, str) and data else []


def _candidates(loaded: LoadedScenario) -> list[tuple[KeyPath, str]]:
    """(key path, absolute path) of every string value of the resolved scenario, resolved
    against the scenario's folder and the data root."""
    from simnet.datasets.root import default_data_root

    roots = [loaded.base_dir]
    with contextlib.suppress(InputError, OSError):
        roots.append(default_data_root())
    out = []
    for path, value in _string_leaves(loaded.scenario.model_dump(mode="json")):
        for root in roots:
            out.append((path, os.path.abspath(Path(root) / os.path.expandvars(value))))
    return out


def _undecodable_file(loaded: LoadedScenario) -> str | None:
    """The first referenced regular file that is not UTF-8 text."""
    for _, candidate in _candidates(loaded):
        if os.path.isfile(candidate):
            with contextlib.suppress(OSError), open(candidate, "rb") as fh:
                try:
                    fh.read(16 * 1024 * 1024).decode("utf-8")
                except UnicodeDecodeError:
                    return candidate
    return None


def _referencing_key(loaded: LoadedScenario, file: str) -> KeyPath | None:
    """The scenario key whose path value names ``file`` or a folder holding it."""
    if loaded.source is None:
        return None
    target = os.path.abspath(file)
    best: tuple[int, KeyPath] | None = None
    for path, candidate in _candidates(loaded):
        inside = target == candidate or target.startswith(candidate.rstrip("/") + "/")
        if inside and (best is None or len(candidate) > best[0]):
            best = (len(candidate), path)
    return None if best is None else best[1]


def _scenario_key(loaded: LoadedScenario, key: str | None) -> KeyPath | None:
    """``key`` as a key path of the scenario data, if it names one."""
    from simnet.scenario import parse_key_path

    if not key or loaded.source is None:
        return None
    try:
        path = parse_key_path(key)
    except ValueError:
        return None
    node: Any = loaded.source.data
    for part in path:
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and isinstance(part, int) and 0 <= part < len(node):
            node = node[part]
        else:
            return path if path[:1] in (("world",), ("network",), ("sensors",)) else None
    return path


def relocate(exc: InputError, loaded: LoadedScenario) -> InputError:
    """``exc`` (about a referenced file) as an error at the scenario key that referenced it."""
    if exc.file is not None and os.path.abspath(exc.file) == os.path.abspath(loaded.file):
        return exc
    key_path = _scenario_key(loaded, exc.key)
    inner_key = None if key_path is not None else exc.key
    if exc.file is not None:
        by_file = _referencing_key(loaded, exc.file)
        if by_file is not None:
            key_path, inner_key = by_file, exc.key if key_path is None else None
    if inner_key and inner_key in exc.message:
        inner_key = None  # the message names it already (``column 4 (top)``)
    where = ""
    if exc.file is not None:
        name = Path(exc.file).name
        where = name if exc.line is None else f"{name}:{exc.line}"
    if key_path is None and loaded.source is None and inner_key:  # built in memory (sweeps)
        return InputError(
            ": ".join(p for p in (where, exc.message) if p), loaded.file, None, inner_key
        )
    inner = ": ".join(p for p in (where, inner_key, exc.message) if p)
    if key_path is None:
        return InputError(inner, loaded.file)
    return _at(loaded, key_path, inner)
