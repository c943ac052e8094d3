"""Sums of long float streams that equal NumPy's ``np.sum`` of the whole array to the bit.

NumPy sums a contiguous float64 array by pairwise summation: an array of ``n`` values is
split at ``n2 = n // 2 - (n // 2) % 8``, each half summed recursively, down to blocks of at
most 128 values, which are summed with eight interleaved accumulators (value ``i`` of a
block into accumulator ``i % 8``, then ``((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))``,
then the last ``n % 8`` values one by one); fewer than 8 values are added one by one from 0.
The split points depend on ``n``, so a stream cannot be summed that way before its length is
known. :class:`StreamSum` keeps the values (in memory up to :data:`SPILL_VALUES`, then in a
temporary file) and, once they are all in, computes NumPy's tree over them reading one block
at a time: the result is ``float(np.sum(values))`` exactly, with memory bounded by a block
and the tree's depth, not by the number of values.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

BLOCK = 128
"""NumPy's pairwise block size (``PW_BLOCKSIZE``)."""

SPILL_VALUES = 1 << 16
"""Values kept in memory before they are appended to the temporary file."""

SUM_VALUES = 1 << 13
"""Values whose leaf blocks are summed at once (bounds the derived rows' temporaries)."""


def block_sum(a: np.ndarray) -> np.ndarray:
    """NumPy's sum of blocks of at most :data:`BLOCK` values, along the last axis.

    Parameters
    ----------
    a : ndarray, shape (..., n), float64
        Blocks of ``n <= BLOCK`` values each.

    Returns
    -------
    ndarray, shape (...)
        What ``a.sum(axis=-1)`` gives for each block on its own.
    """
    n = a.shape[-1]
    res = np.zeros(a.shape[:-1])
    if n < 8:
        for i in range(n):
            res = res + a[..., i]
        return res
    full = n - n % 8
    r = a[..., 0:8].copy()
    for i in range(8, full, 8):  # accumulator j takes values j, j + 8, ... in order
        r += a[..., i : i + 8]
    res = ((r[..., 0] + r[..., 1]) + (r[..., 2] + r[..., 3])) + (
        (r[..., 4] + r[..., 5]) + (r[..., 6] + r[..., 7])
    )
    for i in range(full, n):
        res = res + a[..., i]
    return res


def leaf_sums(values: np.ndarray, sizes: np.ndarray) -> np.ndarray:
    """Sums of consecutive leaf blocks of ``sizes`` values, vectorised over same-size leaves.

    Parameters
    ----------
    values : ndarray, shape (k, m), float64
        ``k`` rows whose first ``sizes.sum() <= m`` values are the leaves, in order.
    sizes : ndarray, shape (L,), int64
        Leaf sizes (each at most :data:`BLOCK`).

    Returns
    -------
    ndarray, shape (k, L)
    """
    starts = np.cumsum(sizes) - sizes
    out = np.empty((values.shape[0], len(sizes)))
    for size in np.unique(sizes).tolist():
        idx = np.flatnonzero(sizes == size)
        cols = starts[idx][:, np.newaxis] + np.arange(size)
        out[:, idx] = block_sum(values[:, cols])
    return out


def _leaf_sizes(n: int) -> Iterator[int]:
    """Sizes of NumPy's leaf blocks of an ``n``-value sum, in order."""
    if n <= BLOCK:
        yield n
        return
    n2 = n // 2
    n2 -= n2 % 8
    yield from _leaf_sizes(n2)
    yield from _leaf_sizes(n - n2)


def _tree_sum(n: int, leaves: Iterator[np.ndarray]) -> np.ndarray:
    """Combine the leaf sums of an ``n``-value sum in NumPy's order (left + right)."""
    if n <= BLOCK:
        return next(leaves)
    n2 = n // 2
    n2 -= n2 % 8
    left = _tree_sum(n2, leaves)
    return left + _tree_sum(n - n2, leaves)


Transform = Callable[[np.ndarray], np.ndarray]
"""Values, shape (n,), to derived rows, shape (k, n)."""


def _one_row(values: np.ndarray) -> np.ndarray:
    return values[np.newaxis, :]


class StreamSum:
    """Float64 values appended in order; :meth:`total` is NumPy's sum of all of them.

    Parameters
    ----------
    folder : Path, optional
        Where the temporary file goes (the system's temporary folder by default).
    """

    def __init__(self, folder: Path | None = None) -> None:
        self.folder = folder
        self.n = 0
        self._buffer: list[np.ndarray] = []
        self._buffered = 0
        self._file: Path | None = None

    def add(self, values: np.ndarray) -> None:
        """Append ``values`` (shape (k,), converted to float64)."""
        v = np.ascontiguousarray(values, dtype=np.float64).reshape(-1)
        if not len(v):
            return
        self._buffer.append(v)
        self._buffered += len(v)
        self.n += len(v)
        if self._buffered >= SPILL_VALUES:
            self._spill()

    def _spill(self) -> None:
        if self._file is None:
            fd, name = tempfile.mkstemp(prefix="simnet-sum-", suffix=".f64", dir=self.folder)
            os.close(fd)
            self._file = Path(name)
        with self._file.open("ab") as fh:
            for v in self._buffer:
                v.tofile(fh)
        self._buffer, self._buffered = [], 0

    def _chunks(self) -> Iterator[np.ndarray]:
        """The values in order, at most :data:`SUM_VALUES` at a time."""
        if self._file is not None:
            with self._file.open("rb") as fh:
                while True:
                    chunk = np.fromfile(fh, dtype=np.float64, count=SUM_VALUES)
                    if not len(chunk):
                        break
                    yield chunk
        for v in self._buffer:
            for start in range(0, len(v), SUM_VALUES):
                yield v[start : start + SUM_VALUES]

    def _leaves(self, rows: Transform) -> Iterator[np.ndarray]:
        """Each leaf block's sums (one per row of ``rows(values)``), in order, reading the
        values chunk by chunk (the leaves within a chunk summed at once)."""
        sizes = np.fromiter(_leaf_sizes(self.n), np.int64)
        ends = np.cumsum(sizes)
        done, offset = 0, 0  # leaves yielded, values consumed by them
        pending = np.zeros(0)
        for chunk in self._chunks():
            pending = np.concatenate([pending, chunk])
            upto = int(np.searchsorted(ends, offset + len(pending), side="right"))
            if upto == done:
                continue
            block = leaf_sums(rows(pending), sizes[done:upto])
            used = int(ends[upto - 1]) - offset
            yield from block.T
            pending, done, offset = pending[used:], upto, offset + used

    def totals(self, rows: Transform) -> np.ndarray:
        """NumPy's ``rows(values).sum(axis=1)`` over every value appended.

        Parameters
        ----------
        rows : callable
            Maps values, shape (n,), to ``k`` rows of derived values, shape (k, n),
            elementwise (e.g. the values masked by several thresholds).

        Returns
        -------
        ndarray, shape (k,)
        """
        if self.n == 0:
            return np.zeros(len(rows(np.zeros(0))))
        return np.asarray(_tree_sum(self.n, self._leaves(rows)))

    def total(self) -> float:
        """``float(np.sum(values))`` of every value appended (0.0 for none)."""
        return float(self.totals(_one_row)[0])

    def close(self) -> None:
        """Remove the temporary file (the sum cannot be taken afterwards)."""
        if self._file is not None:
            self._file.unlink(missing_ok=True)
            self._file = None
        self._buffer, self._buffered = [], 0

    def __del__(self) -> None:
        self.close()
