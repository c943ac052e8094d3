"""Visible fraction of each box from depth-ordered overlap with nearer boxes.

A box's visible fraction is the share of its area that lies inside the image and is not
covered by the box of any nearer person. The union of the covering boxes is evaluated on a
regular ``grid`` x ``grid`` lattice of cell centres inside each box, so the result is exact to
within ``1 / grid`` of the box side (the default 10 gives 0.1-box-width resolution and exact
values 0 and 1 for complete and absent cover). Only boxes with a nearer overlapping box go
through the lattice, against just those occluders; coverage is separable in ``x`` and ``y``,
which makes the test one batched matrix product ``(r, g, m) @ (r, m, g)``.
"""

from __future__ import annotations

import numpy as np


def _occluders(boxes: np.ndarray, depth: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows with at least one nearer overlapping box, and those boxes padded with ``n``.

    Returns
    -------
    rows : ndarray, shape (r,)
    occ : ndarray, shape (r, m)
        Indices of the occluders of each row; ``n`` (an empty dummy box) pads short rows.
    """
    n = len(boxes)
    x1, y1 = boxes[:, 0], boxes[:, 1]
    x2, y2 = x1 + boxes[:, 2], y1 + boxes[:, 3]
    ov = (x1[:, None] < x2[None, :]) & (x2[:, None] > x1[None, :])
    ov &= (y1[:, None] < y2[None, :]) & (y2[:, None] > y1[None, :])
    ov &= depth[None, :] < depth[:, None]
    rows = np.flatnonzero(ov.any(axis=1))
    if len(rows) == 0:
        return rows, np.zeros((0, 0), np.int64)
    sub = ov[rows]
    m = int(sub.sum(axis=1).max())
    idx = np.argsort(~sub, axis=1, kind="stable")[:, :m]
    real = np.take_along_axis(sub, idx, axis=1)
    return rows, np.where(real, idx, n)


def visible_fraction(
    boxes: np.ndarray,
    depth: np.ndarray,
    image_size: tuple[int, int] | None = None,
    grid: int = 10,
) -> np.ndarray:
    """Visible fraction of each box.

    Parameters
    ----------
    boxes : ndarray, shape (n, 4)
        Unclipped boxes ``left, top, width, height`` px.
    depth : ndarray, shape (n,)
        Distance from the camera (any monotone proxy, smaller = nearer). Ties do not occlude
        each other.
    image_size : (width, height) px, optional
        When given, the parts of a box outside the image count as not visible (truncation).
    grid : int
        Lattice points per box side.

    Returns
    -------
    ndarray, shape (n,), float64
        Visible fraction in ``[0, 1]``.
    """
    boxes = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    depth = np.asarray(depth, dtype=np.float64).reshape(-1)
    n = len(boxes)
    if n == 0:
        return np.zeros(0)
    frac = (np.arange(grid) + 0.5) / grid
    px = boxes[:, 0:1] + boxes[:, 2:3] * frac  # (n, g) lattice columns
    py = boxes[:, 1:2] + boxes[:, 3:4] * frac  # (n, g) lattice rows
    if image_size is None:
        ok_x = np.ones(px.shape, bool)
        ok_y = np.ones(py.shape, bool)
    else:
        w, h = image_size
        ok_x = (px >= 0) & (px <= w)
        ok_y = (py >= 0) & (py <= h)
    out = ok_x.mean(axis=1) * ok_y.mean(axis=1)
    rows, occ = _occluders(boxes, depth)
    if len(rows) == 0:
        return out
    pad = np.vstack([boxes, [np.nan, np.nan, np.nan, np.nan]])
    ox1, oy1 = pad[occ, 0], pad[occ, 1]  # (r, m)
    ox2, oy2 = ox1 + pad[occ, 2], oy1 + pad[occ, 3]
    cx, cy = px[rows][:, :, None], py[rows][:, :, None]  # (r, g, 1)
    # in_x[i, a, j]: lattice column a of row i lies within occluder j's x-range
    in_x = ((cx >= ox1[:, None, :]) & (cx <= ox2[:, None, :])).astype(np.float32)
    in_y = ((cy >= oy1[:, None, :]) & (cy <= oy2[:, None, :])).astype(np.float32)
    covered = np.matmul(in_x, in_y.transpose(0, 2, 1)) > 0.5  # (r, g_x, g_y)
    free = ~covered & ok_x[rows][:, :, None] & ok_y[rows][:, None, :]
    out[rows] = free.reshape(len(rows), -1).mean(axis=1)
    return out
