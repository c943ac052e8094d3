"""Array helpers of the trackers."""

from __future__ import annotations

import numpy as np
import pytest

from trackers.arrays import nonzero


@pytest.mark.parametrize("shape", [(0,), (7,), (0, 5), (3, 4), (40, 50), (6, 91, 5), (200, 91)])
def test_nonzero_equals_ndarray_nonzero(shape: tuple[int, ...]) -> None:
    rng = np.random.default_rng(len(shape) + sum(shape))
    for density in (0.0, 0.05, 0.5, 1.0):
        mask = rng.random(shape) < density
        for m in (mask, mask.T):  # also a non-contiguous view
            got, want = nonzero(m), m.nonzero()
            assert len(got) == len(want)
            for g, w in zip(got, want, strict=True):
                assert g.dtype == np.int64
                np.testing.assert_array_equal(g, w)
