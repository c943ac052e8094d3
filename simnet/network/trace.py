"""Contact traces in The ONE simulator's external-events format.

Each line is ``<time> CONN <a> <b> up|down``; blank lines and ``#`` comments are
skipped. A connection is bidirectional. Events with equal times keep file order.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from simnet.errors import InputError


@dataclass(frozen=True)
class ContactEvent:
    """A link ``a``–``b`` (node indices) going up or down at ``time`` s."""

    time: float
    a: int
    b: int
    up: bool


def read_one_trace(
    path: Path, nodes: list[str], ids: str = "name", index_base: int = 0
) -> list[ContactEvent]:
    """Parse a ONE contact trace.

    Parameters
    ----------
    path : Path
        The trace file.
    nodes : list of str
        Node ids in scenario order.
    ids : {"name", "index"}
        Node tokens are node ids, or integers ``index_base + position`` in ``nodes``.
    index_base : int
        Trace index of ``nodes[0]`` when ``ids == "index"``.

    Returns
    -------
    list of ContactEvent
        Sorted by time (stable).

    Raises
    ------
    InputError
        Missing file, or a malformed line (naming the file and the line).
    """
    if not path.is_file():
        raise InputError("file not found", file=path, key="network.topology.path")
    index = {name: i for i, name in enumerate(nodes)}
    events = []
    for lineno, raw in enumerate(path.read_text().splitlines(), start=1):
        text = raw.split("#", 1)[0].strip()
        if text:
            events.append(_parse(text, lineno, path, index, ids, index_base, len(nodes)))
    events.sort(key=lambda e: e.time)
    return events


def _parse(
    text: str, lineno: int, path: Path, index: dict[str, int], ids: str, base: int, n: int
) -> ContactEvent:
    def bad(why: str) -> InputError:
        return InputError(
            f"{why} in {text!r} (expected '<time> CONN <a> <b> up|down')", file=path, line=lineno
        )

    parts = text.split()
    if len(parts) != 5:
        raise bad(f"{len(parts)} fields")
    try:
        time = float(parts[0])
    except ValueError:
        raise bad(f"time {parts[0]!r} is not a number") from None
    if not time >= 0 or time == float("inf"):
        raise bad(f"time {parts[0]} must be finite and >= 0")
    if parts[1] != "CONN":
        raise bad(f"event type {parts[1]!r} is not CONN")
    if parts[4] not in ("up", "down"):
        raise bad(f"state {parts[4]!r} is not up or down")
    a, b = (_node(tok, index, ids, base, n, bad) for tok in parts[2:4])
    if a == b:
        raise bad("a node cannot connect to itself")
    return ContactEvent(time, a, b, parts[4] == "up")


def _node(tok: str, index: dict[str, int], ids: str, base: int, n: int, bad) -> int:  # type: ignore[no-untyped-def]
    if ids == "name":
        if tok not in index:
            raise bad(f"unknown node {tok!r}")
        return index[tok]
    try:
        i = int(tok) - base
    except ValueError:
        raise bad(f"node {tok!r} is not an integer index") from None
    if not 0 <= i < n:
        raise bad(f"node index {tok} outside {base}..{base + n - 1}")
    return i
