"""The people in view of several cameras at one time, in one vectorised pass.

Cameras whose frames fall at the same simulated time see the same world state; the geometry
of their views (projection of every person's cylinder, image-border clipping and occlusion)
needs no random number, so it is computed for all of them at once: every array gets a
leading camera axis (or, where cameras keep different numbers of people, one row per
(camera, person) with a camera index). Each step applies the same floating-point operations
in the same order, element by element, as :func:`simnet.sensing.synthetic.people_in_view`
does for one camera, so the views are bit-identical (``tests/sensing/test_view_batch.py``).

The random parts of a frame (detector, detection order, keypoints, appearance) stay per
camera, each drawing from its own generator in the same order as before, so batching does
not change any output.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from simnet.platform import Pose
from simnet.sensing.camera import NEAR_PLANE, Intrinsics, clamp, rotation
from simnet.sensing.synthetic import _NO_ONE, InView, SyntheticSensor
from simnet.world.base import WorldState


@dataclass(frozen=True)
class ViewRequest:
    """One camera of a batch: its pose at the batch's time and its view settings."""

    pose: Pose
    intr: Intrinsics
    min_height: float
    grid: int
    min_visibility: float


def _outline(world: WorldState, cam_xy: np.ndarray) -> np.ndarray:
    """:func:`~simnet.sensing.camera.cylinder_outline` of every person from every camera,
    shape ``(C, n, 8, 3)`` m (``cam_xy``: ``(C, 2)``)."""
    xy, width, height = world.xy, world.width, world.height
    d = xy[None] - cam_xy[:, None, :]
    dist = np.hypot(d[..., 0], d[..., 1])
    safe = dist > 1e-9
    g = np.where(safe[..., None], d / np.where(safe, dist, 1.0)[..., None], [1.0, 0.0])
    perp = np.stack([g[..., 1], -g[..., 0]], axis=-1)
    r = 0.5 * width[:, None]
    offs = np.stack([perp, -perp, g, -g], axis=-2) * r[None, :, :, None]  # (C, n, 4, 2)
    ring = xy[None, :, None, :] + offs
    pts = np.empty((len(cam_xy), len(xy), 8, 3))
    pts[..., :4, :2] = ring
    pts[..., 4:, :2] = ring
    pts[..., :4, 2] = 0.0
    pts[..., 4:, 2] = height[None, :, None]
    return pts


def _occlusion(
    boxes: np.ndarray, depth: np.ndarray, cam: np.ndarray, size: np.ndarray, grid: int
) -> np.ndarray:
    """:func:`~simnet.sensing.occlusion.visible_fraction` of rows of several cameras at once
    (a box is occluded only by nearer boxes of its own camera ``cam``; ``size``: per row
    image width and height, ``(k, 2)``)."""
    n = len(boxes)
    if n == 0:
        return np.zeros(0)
    frac = (np.arange(grid) + 0.5) / grid
    px = boxes[:, 0:1] + boxes[:, 2:3] * frac
    py = boxes[:, 1:2] + boxes[:, 3:4] * frac
    ok_x = (px >= 0) & (px <= size[:, 0:1])
    ok_y = (py >= 0) & (py <= size[:, 1:2])
    out = ok_x.mean(axis=1) * ok_y.mean(axis=1)
    # overlaps within each camera: its rows padded to the largest camera's count M (pads
    # are NaN boxes, which overlap nothing), shape (C, M, M)
    start = np.searchsorted(cam, np.arange(int(cam[-1]) + 2))
    local = np.arange(n) - start[cam]
    big = int(np.diff(start).max())
    padded = np.full((len(start) - 1, big, 5), np.nan)
    padded[cam, local, :4] = boxes
    padded[cam, local, 4] = depth
    x1, y1, d = padded[..., 0], padded[..., 1], padded[..., 4]
    x2, y2 = x1 + padded[..., 2], y1 + padded[..., 3]
    ov = (x1[:, :, None] < x2[:, None, :]) & (x2[:, :, None] > x1[:, None, :])
    ov &= (y1[:, :, None] < y2[:, None, :]) & (y2[:, :, None] > y1[:, None, :])
    ov &= d[:, None, :] < d[:, :, None]
    sub = ov[cam, local]  # (n, M): the nearer overlapping boxes of each row, own camera
    rows = np.flatnonzero(sub.any(axis=1))
    if len(rows) == 0:
        return out
    sub = sub[rows]
    m = int(sub.sum(axis=1).max())
    idx = np.argsort(~sub, axis=1, kind="stable")[:, :m]
    occ = np.where(np.take_along_axis(sub, idx, axis=1), idx + start[cam[rows]][:, None], n)
    pad = np.vstack([boxes, [np.nan, np.nan, np.nan, np.nan]])
    ox1, oy1 = pad[occ, 0], pad[occ, 1]
    ox2, oy2 = ox1 + pad[occ, 2], oy1 + pad[occ, 3]
    cx, cy = px[rows][:, :, None], py[rows][:, :, None]
    in_x = ((cx >= ox1[:, None, :]) & (cx <= ox2[:, None, :])).astype(np.float32)
    in_y = ((cy >= oy1[:, None, :]) & (cy <= oy2[:, None, :])).astype(np.float32)
    covered = np.matmul(in_x, in_y.transpose(0, 2, 1)) > 0.5
    free = ~covered & ok_x[rows][:, :, None] & ok_y[rows][:, None, :]
    out[rows] = free.reshape(len(rows), -1).mean(axis=1)
    return out


def views_at(world: WorldState, requests: Sequence[ViewRequest]) -> list[InView]:
    """The :class:`~simnet.sensing.synthetic.InView` of every camera in ``requests``.

    Equal, array for array and bit for bit, to calling
    :func:`~simnet.sensing.synthetic.people_in_view` once per camera.
    """
    c = len(requests)
    if len(world.xy) == 0 or c == 0:
        return [_NO_ONE] * c
    pos = np.array([r.pose.position for r in requests])  # (C, 3)
    rot_t = np.stack([rotation(r.pose).T for r in requests])  # (C, 3, 3), each R.T
    # to_camera: (points - position) @ R.T, one (8, 3) @ (3, 3) product per person
    pts = (_outline(world, pos[:, :2]) - pos[:, None, None, :]) @ rot_t[:, None]
    front = pts[..., 2].min(axis=-1) >= NEAR_PLANE  # (C, n)
    cam, idx = np.nonzero(front)
    p = pts[cam, idx]  # (k, 8, 3)
    focal = np.array([r.intr.focal for r in requests])[cam][:, None]
    cx = np.array([r.intr.cx for r in requests])[cam][:, None]
    cy = np.array([r.intr.cy for r in requests])[cam][:, None]
    size = np.array([(r.intr.width, r.intr.height) for r in requests], np.float64)[cam]
    z = p[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(z >= NEAR_PLANE, 1.0 / z, np.nan)
    uv = np.empty((len(p), 8, 2))
    uv[..., 0] = cx + focal * p[..., 0] * inv
    uv[..., 1] = cy + focal * p[..., 1] * inv
    lo, hi = uv.min(axis=1), uv.max(axis=1)
    inside = (hi[:, 0] > 0) & (lo[:, 0] < size[:, 0]) & (hi[:, 1] > 0) & (lo[:, 1] < size[:, 1])
    cam, idx, lo, hi, size = cam[inside], idx[inside], lo[inside], hi[inside], size[inside]
    depth = pts[cam, idx, :, 2].mean(axis=1)
    boxes = np.concatenate([lo, hi - lo], axis=1)
    grids = {r.grid for r in requests}
    if len(grids) == 1:
        vis = _occlusion(boxes, depth, cam, size, grids.pop())
    else:  # cameras with different lattices: one pass per lattice size
        vis = np.empty(len(boxes))
        for g in grids:
            sel = np.isin(cam, [i for i, r in enumerate(requests) if r.grid == g])
            vis[sel] = _occlusion(boxes[sel], depth[sel], cam[sel], size[sel], g)
    c_lo = clamp(boxes[:, :2], 0.0, size)
    c_up = clamp(boxes[:, :2] + boxes[:, 2:], 0.0, size)
    clipped = np.empty_like(boxes)
    clipped[:, :2] = c_lo
    clipped[:, 2:] = c_up - c_lo
    min_h = np.array([max(r.min_height, 1e-9) for r in requests])[cam]
    keep = (clipped[:, 3] >= min_h) & (clipped[:, 2] > 0)
    min_vis = np.array([r.min_visibility for r in requests])[cam]
    keep &= ~(min_vis > 0) | (vis >= min_vis)
    cam, rows = cam[keep], idx[keep].astype(np.int64)
    d = world.xy[rows] - pos[cam, :2]
    rel = world.heading[rows] - np.arctan2(d[:, 1], d[:, 0])
    clipped, vis, depth = clipped[keep], vis[keep], depth[keep]
    bounds = np.searchsorted(cam, np.arange(c + 1))
    return [
        InView(
            rows[a:b],
            clipped[a:b],
            vis[a:b],
            depth[a:b],
            rel[a:b],
        )
        for a, b in zip(bounds[:-1].tolist(), bounds[1:].tolist(), strict=True)
    ]


class ViewBatch:
    """Views of every synthetic camera due at one time, computed at the first request.

    Parameters
    ----------
    sensors : sequence of SyntheticSensor
        The batchable cameras, indexed as given.
    pose_fn : callable
        ``pose_fn(i, t)``: the pose of camera ``i`` at ``t`` s (the platform's true pose).
    state_fn : callable
        ``state_fn(t)``: the world state at ``t`` s (shared by every camera).
    """

    def __init__(
        self,
        sensors: Sequence[SyntheticSensor],
        pose_fn: Callable[[int, float], Pose],
        state_fn: Callable[[float], WorldState],
    ) -> None:
        self.sensors = list(sensors)
        self.pose_fn = pose_fn
        self.state_fn = state_fn
        self.due = np.full(len(self.sensors), np.nan)  # time of each camera's next frame
        self._t: float | None = None
        self._views: dict[int, InView] = {}

    def set_due(self, i: int, t: float) -> None:
        """Camera ``i`` takes its next frame at ``t`` s."""
        self.due[i] = t

    def view(self, i: int, t: float) -> InView:
        """Camera ``i``'s view at ``t`` s (with every other camera due at ``t``)."""
        if self._t != t or i not in self._views:
            world = self.state_fn(t)
            if len(world.xy) == 0:  # an empty world: no pose, no geometry
                return _NO_ONE
            members = np.flatnonzero(self.due == t).tolist()
            if i not in members:
                members.append(i)
            reqs = [self._request(j, t) for j in members]
            self._views = dict(zip(members, views_at(world, reqs), strict=True))
            self._t = t
        return self._views[i]

    def _request(self, j: int, t: float) -> ViewRequest:
        s = self.sensors[j]
        return ViewRequest(self.pose_fn(j, t), s.intr, s.min_height, s.grid, s.min_visibility)
