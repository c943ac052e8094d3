"""Colours: what each identity wears, and the colour of each global track id.

Clothing is a pure function of ``(seed, person_id)``: a top whose front and back differ
(hue at least 60° apart or a clearly different brightness), trousers, hair and skin. Colours
are BGR ``uint8`` (OpenCV's order).
"""

from __future__ import annotations

import colorsys
from dataclasses import dataclass

import numpy as np

from simnet.rng import component_rng

PARTS: tuple[str, ...] = ("top_front", "top_back", "trousers", "hair", "skin")
"""Rows of a clothing array."""

_SKIN_HSV = ((0.03, 0.08), (0.25, 0.55), (0.45, 0.95))  # hue, saturation, value ranges


def _bgr(h: float, s: float, v: float) -> tuple[int, int, int]:
    r, g, b = colorsys.hsv_to_rgb(h % 1.0, s, v)
    return (round(255 * b), round(255 * g), round(255 * r))


def person_clothing(seed: int, person_id: int) -> np.ndarray:
    """Colours ``(5, 3) uint8`` BGR of one identity, rows as in :data:`PARTS`."""
    rng = component_rng(int(seed), f"render/clothing/{int(person_id)}")
    h_front = rng.random()
    h_back = h_front + rng.uniform(1.0 / 6.0, 5.0 / 6.0)  # >= 60° away on the hue circle
    s_front, s_back = rng.uniform(0.35, 0.95, 2)
    v_front, v_back = rng.uniform(0.35, 0.95, 2)
    h_legs, s_legs, v_legs = rng.random(), rng.uniform(0.1, 0.7), rng.uniform(0.15, 0.7)
    hair_v = rng.uniform(0.05, 0.5)
    skin = [rng.uniform(*r) for r in _SKIN_HSV]
    rows = [
        _bgr(h_front, s_front, v_front),
        _bgr(h_back, s_back, v_back),
        _bgr(h_legs, s_legs, v_legs),
        _bgr(0.07, 0.5, hair_v),
        _bgr(*skin),
    ]
    return np.array(rows, dtype=np.uint8)


@dataclass
class Palette:
    """Clothing of every identity of a run, computed once per identity.

    Parameters
    ----------
    seed : int
        The run's seed (same seed, same clothes).
    """

    seed: int

    def __post_init__(self) -> None:
        self._cache: dict[int, np.ndarray] = {}

    def clothing(self, person_id: int) -> np.ndarray:
        """``(5, 3) uint8`` BGR colours of ``person_id`` (see :data:`PARTS`)."""
        pid = int(person_id)
        if pid not in self._cache:
            self._cache[pid] = person_clothing(self.seed, pid)
        return self._cache[pid]


_GOLDEN = 0.6180339887498949


def id_color(global_id: int) -> tuple[int, int, int]:
    """A saturated BGR colour for a track id; consecutive ids get well separated hues."""
    g = int(global_id)
    hue = (g * _GOLDEN) % 1.0
    value = 0.95 if (g // 7) % 2 == 0 else 0.75
    return _bgr(hue, 0.85, value)
