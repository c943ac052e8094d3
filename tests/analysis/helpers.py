"""Small builders for hand-made MOTChallenge row arrays."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np


def rows(items: Iterable[tuple[float, ...]]) -> np.ndarray:
    """``(frame, id, left, top, width, height)`` tuples -> (n, 10) MOTChallenge rows (conf 1)."""
    data = np.asarray(list(items), dtype=np.float64).reshape(-1, 6)
    tail = np.tile([1.0, -1.0, -1.0, -1.0], (len(data), 1))
    return np.hstack([data, tail])


def walker(ident: int, frames: Iterable[int], x0: float, y: float = 0.0) -> list[tuple[float, ...]]:
    """A 20x40 box with id ``ident`` moving 1 px per frame from ``x0``."""
    return [(f, ident, x0 + f, y, 20.0, 40.0) for f in frames]
