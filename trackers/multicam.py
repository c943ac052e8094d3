"""One multi-camera tracker over the detections of every camera (a fusion centre's tracker).

Frames (one camera's detections at one time) are fed in time order. The tracker keeps
*tracklets*, chains of detections of one person, and *identities*, unions of tracklets
(representative: the smallest tracklet id, so identities are numbered by first sighting).

**Continuation**, every frame: a detection ``j`` and a live tracklet ``i`` may be paired

1. *on the ground* (both have a ground position): the tracklet's constant-velocity state
   ``[x, y, ẋ, ẏ]``, predicted to the frame's time, and the detection's position are within
   the squared Mahalanobis gate ``gate``; motion cost ``d²/gate``. A ground tracklet is fed
   by every camera, so one person seen by overlapping cameras is one tracklet;
2. *in the image* (no ground position): the tracklet was seen in this camera within
   ``max_gap_s`` and the IoU of its predicted box (constant velocity in px/s) with the
   detection's box is at least ``min_iou``; motion cost ``1 - IoU``;

and the L2 distance ``a_ij`` from the detection's feature to the tracklet's closest non-empty
orientation bin (:func:`trackers.gallery.min_bin_distance`, the paper's appearance term) is at
most ``max_distance``. The Hungarian algorithm minimises ``motion + app_weight · a``;
unmatched detections start tracklets. A tracklet unseen for ``max_gap_s`` (image) or
``max_coast_s`` (ground) is no longer continued.

**Linking**, when a tracklet that is still an identity of its own reaches ``min_hits``
detections (and again at 2×, 4×, … while it stays alone): it is matched one-to-one with the
other identities by the distance of its gallery to the identity's pooled gallery (the same
distances as the decentralized policies: ``bin_distance`` ``paper`` or ``weighted``), pairs
above ``match_threshold`` dropped (:func:`trackers.association.match`). Impossible pairs are
gated out: an identity with a tracklet seen in the same camera during the tracklet's lifetime
(one camera never sees one person twice at once); with ``time_gating`` (views that do not
overlap) an identity seen in *any* camera overlapping the lifetime by more than
``time_gate_s``, or still seen within ``max_gap_s`` (its overlap may still grow: the
tracklet tries again later); with ground positions, an identity whose last position is
farther from the tracklet's first position than ``max_speed`` × the time between, plus
three standard deviations. A link is final (an online tracker does not undo decisions).

``step`` returns each detection's identity *as known then* (the online label);
:meth:`MultiCameraTracker.identity_of` gives a tracklet's identity now (after later links:
the final label). The same frames in the same order give the same ids.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from trackers.association import match, weighted_bin_distance
from trackers.gallery import (
    GallerySpec,
    cross_distance,
    empty_arrays,
    gallery_add,
    min_bin_distance,
)
from trackers.geometry import iou_matrix
from trackers.ground_sort import CHI2_99_2DOF
from trackers.kalman import ground_update, inv2
from trackers.orientation import s2t_ratio
from trackers.types import Detections

_GROW = 64  # tracklet arrays grow by this many rows at a time


@dataclass(frozen=True)
class MultiCameraParams:
    """Parameters of :class:`MultiCameraTracker` (see the module docstring).

    Distances are L2 between unit features and bin means (``match_threshold`` in the units
    of ``bin_distance``); times in s; ``gate`` is a squared Mahalanobis distance
    (chi-square 99 % for 2 degrees of freedom by default).
    """

    max_distance: float = 1.0
    app_weight: float = 1.0
    min_iou: float = 0.2
    max_gap_s: float = 1.0
    max_coast_s: float = 3.0
    min_hits: int = 5
    match_threshold: float = 0.5
    gamma: float = 1.0
    bin_distance: str = "paper"
    bin_prior: float = 2.0
    time_gating: bool = False
    time_gate_s: float = 0.5
    gate: float = CHI2_99_2DOF
    accel: float = 0.5
    init_speed: float = 1.5
    max_speed: float = 2.5

    def __post_init__(self) -> None:
        positive = ("max_distance", "max_gap_s", "max_coast_s", "match_threshold", "gate")
        for name in (*positive, "accel", "gamma", "max_speed", "init_speed"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")
        if self.app_weight < 0 or not 0 <= self.min_iou <= 1 or self.min_hits < 1:
            raise ValueError("need app_weight >= 0, 0 <= min_iou <= 1, min_hits >= 1")
        if self.bin_distance not in ("paper", "weighted"):
            raise ValueError(f"bin_distance must be paper or weighted, got {self.bin_distance}")


@dataclass(frozen=True)
class CameraFrame:
    """One camera's detections at one time, as the tracker consumes them.

    Attributes
    ----------
    camera : int
        Camera index in ``[0, n_cameras)``.
    time : float
        Time of the frame, s.
    detections : Detections
        Boxes ``(n, 4)`` px, features ``(n, D)`` (required), keypoints ``(n, 4, 3)`` or None.
    ground_xy : ndarray, shape (n, 2), or None
        Ground position of each detection, m (NaN rows where unknown).
    ground_cov : ndarray, shape (n, 2, 2), or None
        Their covariances, m².
    """

    camera: int
    time: float
    detections: Detections
    ground_xy: np.ndarray | None = None
    ground_cov: np.ndarray | None = None


def predict_ground(
    x: np.ndarray, P: np.ndarray, dt: np.ndarray, accel: float
) -> tuple[np.ndarray, np.ndarray]:
    """Constant-velocity prediction of ground states over per-row intervals.

    Parameters
    ----------
    x : ndarray, shape (k, 4)
    P : ndarray, shape (k, 4, 4)
    dt : ndarray, shape (k,)
        Seconds to predict each row forward (>= 0).
    accel : float
        White-acceleration std, m/s².

    Returns
    -------
    x_pred (k, 4), P_pred (k, 4, 4)
    """
    k = len(x)
    F = np.broadcast_to(np.eye(4), (k, 4, 4)).copy()
    F[:, 0, 2] = F[:, 1, 3] = dt
    q = accel**2
    Q = np.zeros((k, 4, 4))
    Q[:, 0, 0] = Q[:, 1, 1] = q * dt**4 / 4.0
    Q[:, 2, 2] = Q[:, 3, 3] = q * dt**2
    Q[:, 0, 2] = Q[:, 2, 0] = Q[:, 1, 3] = Q[:, 3, 1] = q * dt**3 / 2.0
    x_pred = np.einsum("kij,kj->ki", F, x)
    P_pred = F @ P @ np.swapaxes(F, 1, 2) + Q
    return x_pred, P_pred


class _Tracklets:
    """Growable per-tracklet arrays (row ``r`` is tracklet id ``r + 1``)."""

    def __init__(self, n_cameras: int, spec: GallerySpec, dim: int) -> None:
        self.n, self.cap = 0, 0
        self.c, self.spec, self.dim = n_cameras, spec, dim
        self.hits = np.zeros(0, np.int64)
        self.next_try = np.zeros(0, np.int64)
        self.cam_first = np.zeros((0, n_cameras))
        self.cam_last = np.zeros((0, n_cameras))
        self.cam_box = np.zeros((0, n_cameras, 4))
        self.cam_vel = np.zeros((0, n_cameras, 4))
        self.gallery = empty_arrays((0,), spec, dim)
        self.has_ground = np.zeros(0, bool)
        self.x = np.zeros((0, 4))
        self.P = np.zeros((0, 4, 4))
        self.x_time = np.zeros(0)
        self.first_xy = np.zeros((0, 2))
        self.first_sd = np.zeros(0)
        self.last_cam = np.zeros(0, np.int64)
        self.last_R = np.zeros((0, 2, 2))

    def grow(self, m: int) -> np.ndarray:
        """Rows for ``m`` new tracklets."""
        need = self.n + m
        if need > self.cap:
            extra = max(_GROW, need - self.cap)
            self._extend(extra)
        rows = np.arange(self.n, need)
        self.n = need
        return rows

    def _extend(self, extra: int) -> None:
        c = self.c

        def more(a: np.ndarray, fill: float) -> np.ndarray:
            return np.concatenate([a, np.full((extra, *a.shape[1:]), fill, a.dtype)])

        self.hits, self.next_try = more(self.hits, 0), more(self.next_try, 0)
        self.cam_first, self.cam_last = more(self.cam_first, np.inf), more(self.cam_last, -np.inf)
        self.cam_box, self.cam_vel = more(self.cam_box, 0.0), more(self.cam_vel, 0.0)
        new = empty_arrays((extra,), self.spec, self.dim)
        self.gallery = tuple(  # type: ignore[assignment]
            np.concatenate([a, b]) for a, b in zip(self.gallery, new, strict=True)
        )
        self.has_ground = more(self.has_ground, False)
        self.x, self.P, self.x_time = more(self.x, 0.0), more(self.P, 0.0), more(self.x_time, 0.0)
        self.first_xy, self.first_sd = more(self.first_xy, np.nan), more(self.first_sd, 0.0)
        self.last_cam, self.last_R = more(self.last_cam, -1), more(self.last_R, 0.0)
        self.cap += extra
        assert self.cam_first.shape[1] == c

    @property
    def last_time(self) -> np.ndarray:
        return self.cam_last[: self.n].max(axis=1)

    @property
    def first_time(self) -> np.ndarray:
        return self.cam_first[: self.n].min(axis=1)


class MultiCameraTracker:
    """Global identities over the detections of ``n_cameras`` cameras (module docstring).

    Parameters
    ----------
    n_cameras : int
    spec : GallerySpec
        Orientation (or mean) gallery of each tracklet.
    params : MultiCameraParams
    dim : int
        Feature dimension D.
    """

    def __init__(
        self, n_cameras: int, spec: GallerySpec, params: MultiCameraParams, dim: int
    ) -> None:
        if spec.kind not in ("mean", "orientation"):
            raise ValueError(f"identity galleries are mean or orientation, got {spec.kind!r}")
        self.n_cameras, self.spec, self.p, self.dim = n_cameras, spec, params, dim
        self.t = _Tracklets(n_cameras, spec, dim)
        self._parent = np.zeros(0, np.int64)  # union-find over rows
        self._rng = np.random.default_rng(0)  # GallerySpec.assign's argument; never drawn
        self.time = -np.inf
        self.links = 0

    @property
    def n_identities(self) -> int:
        """Tracklets started so far (identities are unions of them)."""
        return self.t.n

    def identity_of(self, tracklet_ids: np.ndarray) -> np.ndarray:
        """Current identity (smallest tracklet id of its union) of tracklets ``(m,)``."""
        rows = np.asarray(tracklet_ids, np.int64) - 1
        return np.array([self._find(int(r)) + 1 for r in rows], np.int64)

    def _find(self, r: int) -> int:
        parent = self._parent
        root = r
        while parent[root] != root:
            root = int(parent[root])
        while parent[r] != root:
            parent[r], r = root, int(parent[r])
        return root

    # --- one frame ------------------------------------------------------------------------

    def step(self, frame: CameraFrame) -> tuple[np.ndarray, np.ndarray]:
        """Tracklet ids and identity ids ``(n,)`` of one camera frame's detections (>= 1)."""
        dets, now, cam = frame.detections, float(frame.time), frame.camera
        if now < self.time:
            raise ValueError(f"frames must come in time order: {now} after {self.time}")
        if dets.features is None and len(dets):
            raise ValueError("the multi-camera tracker needs features")
        self.time = now
        n = len(dets)
        if n == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        assert dets.features is not None
        z, R = _ground_of(frame)
        s2t = np.full(n, np.nan) if dets.keypoints is None else s2t_ratio(dets.keypoints)
        slot = self.spec.assign(s2t, self._rng)
        feats = dets.features.astype(np.float32)
        rows = np.full(n, -1, np.int64)
        d, r = self._continue(cam, now, dets.boxes, feats, z, R)
        rows[d] = r
        if len(d):
            self._update(d, r, cam, now, dets.boxes, z, R)
        new = np.flatnonzero(rows < 0)
        rows[new] = self._birth(new, cam, now, dets.boxes, z, R)
        gallery_add(self.t.gallery, (rows,), feats, slot, self.spec, unique=True)
        self.t.hits[rows] += 1
        ready = rows[self.t.hits[rows] >= self.t.next_try[rows]]
        if len(ready):
            self._link(np.sort(ready))
        ident = np.array([self._find(int(q)) + 1 for q in rows], np.int64)
        return rows + 1, ident

    # --- continuation ---------------------------------------------------------------------

    def _continue(
        self,
        cam: int,
        now: float,
        boxes: np.ndarray,
        feats: np.ndarray,
        z: np.ndarray,
        R: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """``(detection, tracklet row)`` pairs of least total cost among allowed ones."""
        t, p = self.t, self.p
        has_z = np.isfinite(z[:, 0])
        in_cam = np.flatnonzero(now - t.cam_last[: t.n, cam] <= p.max_gap_s)
        grounded = (
            np.flatnonzero(t.has_ground[: t.n] & (now - t.last_time <= p.max_coast_s))
            if has_z.any()
            else np.zeros(0, np.int64)
        )
        cand = np.union1d(in_cam, grounded)
        if len(cand) == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        gal = tuple(a[cand] for a in t.gallery)
        app = min_bin_distance(gal, feats).T  # (n, m)
        cost = np.full(app.shape, np.inf)
        if len(grounded) and has_z.any():
            g = np.searchsorted(cand, grounded)
            d2 = self._mahalanobis(grounded, cam, now, z, R)  # (n, len(grounded))
            cost[:, g] = np.where(d2 <= p.gate, d2 / p.gate, np.inf)
        if len(in_cam):
            c = np.searchsorted(cand, in_cam)
            gap = (now - t.cam_last[in_cam, cam])[:, None]
            pred = t.cam_box[in_cam, cam] + t.cam_vel[in_cam, cam] * gap
            iou = iou_matrix(boxes, pred)
            img = np.where((iou >= p.min_iou) & ~has_z[:, None], 1.0 - iou, np.inf)
            cost[:, c] = np.minimum(cost[:, c], img)
        cost = np.where(app <= p.max_distance, cost + p.app_weight * app, np.inf)
        allowed = np.isfinite(cost)
        if not allowed.any():
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        big = cost[allowed].max() + 1e6
        di, ci = linear_sum_assignment(np.where(allowed, cost, big))
        ok = allowed[di, ci]
        return di[ok].astype(np.int64), cand[ci[ok]].astype(np.int64)

    def _mahalanobis(
        self, rows: np.ndarray, cam: int, now: float, z: np.ndarray, R: np.ndarray
    ) -> np.ndarray:
        """Squared Mahalanobis distances ``(n, len(rows))`` (inf for detections without z).

        A tracklet last updated by another camera carries that camera's pose bias, which
        this camera does not share: its last measurement covariance is added to ``S``.
        """
        t = self.t
        d2 = np.full((len(z), len(rows)), np.inf)
        di = np.flatnonzero(np.isfinite(z[:, 0]))
        xp, Pp = predict_ground(t.x[rows], t.P[rows], now - t.x_time[rows], self.p.accel)
        Pk = Pp[:, :2, :2] + np.where((t.last_cam[rows] != cam)[:, None, None], t.last_R[rows], 0)
        S = Pk[None] + R[di][:, None]
        Sinv, _ = inv2(S)
        nu = z[di][:, None, :] - xp[None, :, :2]
        d2[di] = np.einsum("dti,dtij,dtj->dt", nu, Sinv, nu)
        return d2

    def _update(
        self,
        d: np.ndarray,
        r: np.ndarray,
        cam: int,
        now: float,
        boxes: np.ndarray,
        z: np.ndarray,
        R: np.ndarray,
    ) -> None:
        t = self.t
        prev = t.cam_last[r, cam]
        gap = now - prev
        recent = (gap <= self.p.max_gap_s) & (gap > 0)
        safe = np.where(recent, gap, 1.0)[:, None]
        t.cam_vel[r, cam] = np.where(recent[:, None], (boxes[d] - t.cam_box[r, cam]) / safe, 0.0)
        t.cam_box[r, cam] = boxes[d]
        t.cam_last[r, cam] = now
        t.cam_first[r, cam] = np.minimum(t.cam_first[r, cam], now)
        has = np.isfinite(z[d, 0])
        dz, rz = d[has], r[has]
        if len(dz) == 0:
            return
        old = t.has_ground[rz]
        xp, Pp = predict_ground(t.x[rz], t.P[rz], now - t.x_time[rz], self.p.accel)
        xu, Pu = ground_update(xp, Pp, z[dz], R[dz])
        x0, P0 = self._initial(z[dz], R[dz])
        t.x[rz] = np.where(old[:, None], xu, x0)
        t.P[rz] = np.where(old[:, None, None], Pu, P0)
        t.x_time[rz] = now
        t.last_cam[rz], t.last_R[rz] = cam, R[dz]
        fresh = ~old
        t.first_xy[rz[fresh]] = z[dz[fresh]]
        t.first_sd[rz[fresh]] = np.sqrt(np.trace(R[dz[fresh]], axis1=1, axis2=2))
        t.has_ground[rz] = True

    def _initial(self, z: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        m = len(z)
        x = np.zeros((m, 4))
        x[:, :2] = z
        P = np.zeros((m, 4, 4))
        P[:, :2, :2] = R
        P[:, 2, 2] = P[:, 3, 3] = self.p.init_speed**2
        return x, P

    def _birth(
        self,
        d: np.ndarray,
        cam: int,
        now: float,
        boxes: np.ndarray,
        z: np.ndarray,
        R: np.ndarray,
    ) -> np.ndarray:
        t = self.t
        rows = t.grow(len(d))
        self._parent = np.concatenate([self._parent, rows])
        t.next_try[rows] = self.p.min_hits
        t.cam_first[rows, cam] = now
        t.cam_last[rows, cam] = now
        t.cam_box[rows, cam] = boxes[d]
        has = np.isfinite(z[d, 0])
        if has.any():
            x, P = self._initial(z[d[has]], R[d[has]])
            g = rows[has]
            t.x[g], t.P[g], t.x_time[g] = x, P, now
            t.last_cam[g], t.last_R[g] = cam, R[d[has]]
            t.first_xy[g] = z[d[has]]
            t.first_sd[g] = np.sqrt(np.trace(R[d[has]], axis1=1, axis2=2))
            t.has_ground[g] = True
        return rows

    # --- linking tracklets into identities ------------------------------------------------

    def _link(self, ready: np.ndarray) -> None:
        """Match lone tracklets that reached their next hit count to other identities."""
        t = self.t
        roots = np.array([self._find(int(q)) for q in range(t.n)], np.int64)
        alone = ready[np.bincount(roots, minlength=t.n)[ready] == 1]
        t.next_try[ready] = 2 * t.hits[ready]  # try again at twice the evidence
        if len(alone) == 0:
            return
        cand = np.setdiff1d(np.unique(roots[t.hits[: t.n] >= self.p.min_hits]), alone)
        if len(cand) == 0:
            return
        bins, counts = self._pooled(roots, cand)
        own = tuple(a[alone] for a in t.gallery)
        dist = self._distance(own[0], own[1], bins, counts)
        dist = np.where(self._impossible(alone, roots, cand), np.inf, dist)
        r, c = match(dist, self.p.match_threshold, self.p.gamma)
        for i, j in zip(r.tolist(), c.tolist(), strict=True):
            a, b = int(alone[i]), int(cand[j])
            lo, hi = min(a, b), max(a, b)
            self._parent[hi] = lo
            self.links += 1

    def _pooled(self, roots: np.ndarray, cand: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Bin means ``(m, L, D)`` and counts ``(m, L)`` pooled over each identity's tracklets."""
        t = self.t
        bins, counts = t.gallery[0][: t.n], t.gallery[1][: t.n]
        index = np.searchsorted(cand, roots)
        member = (index < len(cand)) & (cand[np.minimum(index, len(cand) - 1)] == roots)
        sums = np.zeros((len(cand), *bins.shape[1:]), np.float64)
        n = np.zeros((len(cand), bins.shape[1]), np.float64)
        np.add.at(sums, index[member], bins[member] * counts[member][..., None])
        np.add.at(n, index[member], counts[member])
        return (sums / np.maximum(n, 1)[..., None]).astype(np.float32), n.astype(np.int64)

    def _distance(
        self, bins_a: np.ndarray, counts_a: np.ndarray, bins_b: np.ndarray, counts_b: np.ndarray
    ) -> np.ndarray:
        if self.p.bin_distance == "weighted":
            return weighted_bin_distance(bins_a, counts_a, bins_b, counts_b, self.p.bin_prior)
        d = cross_distance(bins_a, counts_a, bins_b, counts_b, self.spec.kind)
        return d / np.sqrt(self.spec.slots)  # RMS over bins, as the gallery policies

    def _impossible(self, alone: np.ndarray, roots: np.ndarray, cand: np.ndarray) -> np.ndarray:
        """``(len(alone), len(cand))``: pairs ruled out by views, time or distance."""
        t, p = self.t, self.p
        out = np.zeros((len(alone), len(cand)), bool)
        first, last = t.cam_first[: t.n], t.cam_last[: t.n]
        for j, root in enumerate(cand.tolist()):
            members = np.flatnonzero(roots == root)
            mf, ml = first[members], last[members]  # (k, C)
            for i, a in enumerate(alone.tolist()):
                af, al = first[a], last[a]  # (C,)
                same = (np.minimum(ml, al) >= np.maximum(mf, af)).any()
                out[i, j] = same
                if p.time_gating and not same:
                    live = ml.max() >= self.time - p.max_gap_s  # may still overlap more
                    overlap = np.minimum(ml.max(axis=1), al.max()) - np.maximum(
                        mf.min(axis=1), af.min()
                    )
                    out[i, j] = bool(live or (overlap > p.time_gate_s).any())
                if not out[i, j] and t.has_ground[a]:
                    out[i, j] = not self._reachable(a, members)
        return out

    def _reachable(self, a: int, members: np.ndarray) -> bool:
        """Could tracklet ``a``'s first position be reached from the identity's last one?"""
        t = self.t
        grounded = members[t.has_ground[members]]
        if len(grounded) == 0:
            return True
        last = grounded[np.argmax(t.x_time[grounded])]
        gap = abs(float(t.cam_first[a].min()) - float(t.x_time[last]))
        dist = float(np.hypot(*(t.first_xy[a] - t.x[last, :2])))
        sd = float(t.first_sd[a]) + float(np.sqrt(np.trace(t.P[last, :2, :2])))
        return dist <= self.p.max_speed * gap + 3.0 * sd


def _ground_of(frame: CameraFrame) -> tuple[np.ndarray, np.ndarray]:
    """Ground positions ``(n, 2)`` and covariances ``(n, 2, 2)``, NaN where unknown."""
    n = len(frame.detections)
    if frame.ground_xy is None or frame.ground_cov is None:
        return np.full((n, 2), np.nan), np.full((n, 2, 2), np.nan)
    z = np.array(frame.ground_xy, np.float64).reshape(n, 2)
    R = np.array(frame.ground_cov, np.float64).reshape(n, 2, 2)
    bad = ~(np.isfinite(z).all(axis=1) & np.isfinite(R).all(axis=(1, 2)))
    z[bad], R[bad] = np.nan, np.nan
    return z, R
