"""Small array helpers for the trackers' hot paths."""

from __future__ import annotations

import numpy as np

_FLAT_SEARCH = 1024  # elements from which a flat search beats ``ndarray.nonzero``


def nonzero(mask: np.ndarray) -> tuple[np.ndarray, ...]:
    """``mask.nonzero()`` (indices in row-major order, int64), for any ``mask.ndim >= 1``.

    From ``_FLAT_SEARCH`` elements on, one flat search and an unravel: on NumPy 2 several
    times faster than ``nonzero`` on 2-D masks of a few thousand elements (the trackers'
    gating and pair masks); smaller masks use ``nonzero`` itself (fewer calls).
    """
    if mask.size < _FLAT_SEARCH:
        return mask.nonzero()
    return np.unravel_index(np.flatnonzero(mask), mask.shape)


def flat_view(a: np.ndarray) -> np.ndarray:
    """``a`` as a 1-D view, for scatters by flat (row-major) index: on a few thousand
    elements several times faster than indexing by one index array per axis (gathers can
    use ``a.ravel()``, a row-major copy where ``a`` is not contiguous).

    Raises
    ------
    ValueError
        If ``a`` is not C-contiguous (a flat copy would silently drop the writes).
    """
    if not a.flags.c_contiguous:
        raise ValueError("flat_view needs a C-contiguous array")
    return a.reshape(-1)
