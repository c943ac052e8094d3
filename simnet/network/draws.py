"""Fast scalar random draws for per-message decisions.

Drawing one number at a time from a ``numpy.random.Generator`` costs about half a
microsecond of call overhead; a :class:`DrawStream` draws blocks and hands them out
one by one, so the sequence is still a pure function of the generator's seed.
"""

from __future__ import annotations

import numpy as np

_BLOCK = 4096


class DrawStream:
    """Uniform, standard normal and unit exponential variates served from blocks.

    Parameters
    ----------
    rng : numpy.random.Generator
        The component's generator; the stream owns it from now on.
    """

    __slots__ = ("_exp", "_ie", "_in", "_iu", "_norm", "_uni", "rng")

    def __init__(self, rng: np.random.Generator) -> None:
        self.rng = rng
        self._uni: list[float] = []
        self._norm: list[float] = []
        self._exp: list[float] = []
        self._iu = self._in = self._ie = 0

    def uniform(self) -> float:
        """One draw from U[0, 1)."""
        i = self._iu
        if i >= len(self._uni):
            self._uni = self.rng.random(_BLOCK).tolist()
            i = 0
        self._iu = i + 1
        return self._uni[i]

    def normal(self) -> float:
        """One draw from N(0, 1)."""
        i = self._in
        if i >= len(self._norm):
            self._norm = self.rng.standard_normal(_BLOCK).tolist()
            i = 0
        self._in = i + 1
        return self._norm[i]

    def exponential(self) -> float:
        """One draw from the exponential distribution with mean 1."""
        i = self._ie
        if i >= len(self._exp):
            self._exp = self.rng.standard_exponential(_BLOCK).tolist()
            i = 0
        self._ie = i + 1
        return self._exp[i]
