"""Array helpers of the trackers."""

from __future__ import annotations

import numpy as np
import pytest

from trackers.arrays import flat_view, nonzero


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


def test_flat_view_writes_through_and_refuses_copies() -> None:
    a = np.arange(12).reshape(3, 4)
    rows, cols = np.array([0, 2, 2]), np.array([3, 0, 1])
    flat_view(a)[rows * 4 + cols] = -1
    assert a[0, 3] == a[2, 0] == a[2, 1] == -1 and (a >= 0).sum() == 9
    np.testing.assert_array_equal(flat_view(a)[rows * 4 + cols], a[rows, cols])
    with pytest.raises(ValueError):
        flat_view(a.T)
