"""SORT on the ground plane: a world-frame constant-velocity Kalman per person.

Per frame (``dt`` seconds after the previous one):

1. every track ``[x, y, ẋ, ẏ]`` (m, m/s) is predicted with white acceleration of std
   ``accel`` m/s²;
2. each detection's foot point is back-projected through the camera's *estimated* pose
   (:func:`trackers.ground_projection.back_project`), giving a ground position and a
   covariance ``R_j`` from the box noise and the pose error (plus ``meas_floor`` m for the
   foot-point model: the box bottom is the near edge of the feet, not their centre);
3. the squared Mahalanobis distance ``d²_ij = νᵀ S⁻¹ ν`` with ``S_ij = P_i + R_j`` gates pairs
   (``gate``: chi-square 99 % for 2 degrees of freedom), and so does the likelihood test
   against a new person: a pair is allowed only if ``N(ν; 0, S) > new_density`` (per m²),
   so a long-coasting track with a wide covariance claims only detections close to its
   prediction; the Hungarian algorithm minimizes ``Σ d² + ln det S`` (the negative
   log-likelihood up to a constant); when every gated row and column has a single
   candidate the pairs are taken directly;
4. matched tracks are updated, unmatched detections start tracks (zero velocity, std
   ``init_speed`` m/s); a track dies after more than ``max_age`` unmatched frames *in
   view* (its predicted position projects inside the image), or after ``max_coast`` s
   without a match whatever the view: a moving camera that looks away and back finds
   its people under their old ids;
5. a track is reported when matched this frame once it has been matched ``min_hits``
   times (or while the frame count is at most ``min_hits``), with the matched detection's
   box as its image box. Unlike SORT, the count is not reset by a miss: a confirmed
   person coming back into view is reported at once.

Detections whose ground position cannot be measured (ray above the horizon, beyond
``max_range``, box cut by the image's bottom edge) are not tracked; they are counted in
:attr:`GroundSortTracker.dropped`.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment

from trackers.base import Tracker
from trackers.ground_camera import ViewAware, _project_ground_jacobian
from trackers.ground_projection import GroundMeasurements, back_project
from trackers.kalman import ground_cv_matrices, ground_predict, ground_update, inv2
from trackers.types import Detections, TrackFrame

#: 99 % quantile of the chi-square distribution with 2 degrees of freedom.
CHI2_99_2DOF = 9.2103

_EYE2 = np.eye(2)
_EYE2.setflags(write=False)
_LOG_2PI_X2 = float(2.0 * np.log(2.0 * np.pi))
_NO_ROWS = np.zeros(0, np.int64)
_NO_ROWS.setflags(write=False)


def gated_assignment(
    cost: np.ndarray, gated: np.ndarray, unmatched_cost: float | np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Minimum-cost one-to-one assignment among allowed pairs.

    Parameters
    ----------
    cost : ndarray, shape (n_det, n_trk)
    gated : ndarray, shape (n_det, n_trk), bool
        True where a pair is allowed.
    unmatched_cost : float or ndarray, shape (n_det,), optional
        Cost of leaving a detection unmatched (it starts a new track). With it, the
        assignment minimizes the total cost over pairs *and* unmatched detections, so a
        pair is taken only when it is cheaper than the alternative (the usual augmented
        matrix: one private "new track" column per detection). Without it, every allowed
        pair that can be taken is taken (the largest assignment, then the cheapest).

    Returns
    -------
    pairs : ndarray, shape (k, 2), int64
        ``(detection, track)`` pairs.
    unmatched_dets, unmatched_trks : ndarray, int64
    """
    n_det, n_trk = cost.shape
    if n_det == 0 or n_trk == 0:
        return np.zeros((0, 2), np.int64), np.arange(n_det), np.arange(n_trk)
    if unmatched_cost is not None:
        u = np.asarray(unmatched_cost, dtype=np.float64)
        gated = gated & (cost < (u if u.ndim == 0 else u[:, None]))
    row_deg, col_deg = gated.sum(axis=1), gated.sum(axis=0)
    top = int(row_deg.max())
    if top == 0:
        pairs = np.zeros((0, 2), np.int64)
    elif top == 1 and col_deg.max() == 1:
        pairs = np.argwhere(gated)
    elif unmatched_cost is None:
        big = np.where(gated, cost, 0.0).max() + 1e6
        rows, cols = linear_sum_assignment(np.where(gated, cost, big))
        ok = gated[rows, cols]
        pairs = np.stack([rows[ok], cols[ok]], axis=1)
    else:
        u = np.full(n_det, float(u)) if u.ndim == 0 else u
        pairs = _augmented_assignment(cost, gated, u, row_deg, col_deg)
    pairs = pairs.astype(np.int64, copy=False)
    free_d = np.ones(n_det, bool)
    free_d[pairs[:, 0]] = False
    free_t = np.ones(n_trk, bool)
    free_t[pairs[:, 1]] = False
    return pairs, np.flatnonzero(free_d), np.flatnonzero(free_t)


def _augmented_assignment(
    cost: np.ndarray, gated: np.ndarray, u: np.ndarray, row_deg: np.ndarray, col_deg: np.ndarray
) -> np.ndarray:
    """Pairs ``(k, 2)`` of the cheapest assignment where detection ``i`` may instead take
    its own "new track" column at cost ``u[i]`` (the gate already requires ``cost < u``);
    ``row_deg`` and ``col_deg`` are the gate's row and column sums.

    A detection with a single allowed track that no other detection may take is paired
    directly (cheaper than a birth, no competition); the rest — a union of whole connected
    components of the gate graph — goes to the Hungarian algorithm.
    """
    first = np.argmax(gated, axis=1)
    lone = (row_deg == 1) & (col_deg[first] == 1)
    direct = np.flatnonzero(lone)
    active = np.flatnonzero((row_deg > 0) & ~lone)
    direct_pairs = np.empty((len(direct), 2), np.int64)
    direct_pairs[:, 0] = direct
    direct_pairs[:, 1] = first[direct]
    if len(active) == 0:
        return direct_pairs
    if len(active) == 1:  # one contested detection: its cheapest allowed track (< its birth)
        i = int(active[0])
        j = int(np.argmin(np.where(gated[i], cost[i], np.inf)))  # first minimum, as LSA
        return _merge_pairs(direct_pairs, np.array([[i, j]], np.int64))
    g_rows = gated[active]
    cols = np.flatnonzero(g_rows.any(axis=0))
    c = cost[active][:, cols]
    g = g_rows[:, cols]
    n_trk = len(cols)
    u_act = u[active]
    big = float(np.where(g, c, 0.0).max() + u_act.max() + 1e6)
    m = len(active)
    aug = np.full((m, n_trk + m), big)
    aug[:, :n_trk] = np.where(g, c, big)
    aug.reshape(-1)[n_trk :: n_trk + m + 1] = u_act  # aug[i, n_trk + i] = u_act[i]
    r, k = linear_sum_assignment(aug)
    # A pair outside the gate (cost ``big``) is never optimal: the row's own birth column,
    # cheaper by more than 1e6, is free or held by another row at cost ``big``.
    ok = k < n_trk
    solved = np.empty((int(np.count_nonzero(ok)), 2), np.int64)
    solved[:, 0] = active[r[ok]]
    solved[:, 1] = cols[k[ok]]
    return _merge_pairs(direct_pairs, solved)


def _merge_pairs(direct: np.ndarray, solved: np.ndarray) -> np.ndarray:
    """Two sets of ``(detection, track)`` pairs ``(k, 2)``, each sorted by detection, as one
    sorted by detection."""
    if len(direct) == 0:
        return solved
    out = np.concatenate([direct, solved])
    return out[np.argsort(out[:, 0])]


def _ellipse_variance(J: np.ndarray, P: np.ndarray) -> np.ndarray:
    """``diag(J P Jᵀ)`` ``(k, 2)`` of Jacobians ``J (k, 2, 2)`` and covariances ``P (k, 2, 2)``:
    as batched products for a few tracks, element by element for many (whichever numpy
    does faster; it only decides the in-view test)."""
    if len(J) < 48:
        return ((J @ P) * J).sum(axis=2)
    a, b = J[:, :, 0], J[:, :, 1]
    return a * a * P[:, None, 0, 0] + 2.0 * a * b * P[:, None, 0, 1] + b * b * P[:, None, 1, 1]


def _take(a: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """``a[rows]`` for sorted unique ``rows``, without the copy when they are all rows."""
    return a if len(rows) == len(a) else a[rows]


class GroundTracker(ViewAware, Tracker):
    """Base of trackers whose state lives on the ground plane.

    Subclasses keep ``_ids (k,)``, ``_x (k, 4)`` and ``_P (k, 4, 4)`` and fill
    :attr:`reported_ground` with the ground positions of the tracks of the last
    :class:`TrackFrame` they returned.
    """

    reported_ground: np.ndarray
    dropped: dict[str, int]

    def ground_states(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Ids ``(k,)``, states ``(k, 4)`` ``[x, y, ẋ, ẏ]`` and covariances ``(k, 4, 4)`` of
        every live track, at the time of the last step."""
        return self._ids.copy(), self._x.copy(), self._P.copy()

    def measure(self, detections: Detections, rows: np.ndarray) -> GroundMeasurements:
        """Ground measurements of ``detections`` rows, drops added to :attr:`dropped`."""
        if self.view is None:
            raise ValueError("a ground-plane tracker needs set_view() before every step")
        m = back_project(
            _take(detections.boxes, rows),
            self.view,
            self.foot_sigma_u,
            self.foot_sigma_v,
            self.max_range,
            foot_offset=self.foot_offset,
            lean=True,
        )
        for k, v in m.dropped.items():
            self.dropped[k] = self.dropped.get(k, 0) + v
        return m


class GroundSortTracker(GroundTracker):
    """World-frame SORT (see the module docstring).

    Parameters
    ----------
    max_age : int
        Frames a track may go unmatched before it is deleted.
    min_hits : int
        Matches before a track is reported.
    min_score : float, optional
        Detections scoring below this are ignored.
    gate : float
        Largest squared Mahalanobis distance of a match (default chi-square 99 %, 2 dof).
    accel : float
        White-acceleration std of the motion model, m/s².
    init_speed : float
        Initial velocity std of a new track, m/s.
    meas_floor : float
        Std added to each measurement axis for the foot-point model, m.
    foot_sigma_u, foot_sigma_v : float
        Foot-point pixel std as fractions of the box width and height.
    max_range : float
        Detections farther than this from the camera's ground position are dropped, m.
    foot_offset : float
        Box foot point to body centre along the ground, m (about a body radius).
    max_coast : float
        Longest time a track survives without a match, s.
    new_density : float
        Density of new people (and clutter) per m² that a match must beat.
    view_sigma : float
        A miss counts towards ``max_age`` only when the track's predicted position and its
        ``view_sigma``-std pixel ellipse lie inside the image.
    rng : numpy.random.Generator, optional
        Unused (deterministic).
    """

    def __init__(
        self,
        max_age: int = 4,
        min_hits: int = 3,
        min_score: float | None = None,
        gate: float = CHI2_99_2DOF,
        accel: float = 0.5,
        init_speed: float = 1.5,
        meas_floor: float = 0.1,
        foot_sigma_u: float = 0.05,
        foot_sigma_v: float = 0.06,
        max_range: float = 60.0,
        foot_offset: float = 0.25,
        max_coast: float = 15.0,
        new_density: float = 1e-4,
        view_sigma: float = 2.0,
        rng: np.random.Generator | None = None,
    ) -> None:
        super().__init__(rng)
        if view_sigma < 0:
            raise ValueError(f"view_sigma must be >= 0, got {view_sigma}")
        self.view_sigma = float(view_sigma)
        if max_coast < 0 or new_density <= 0:
            raise ValueError("max_coast must be >= 0 and new_density > 0")
        self.max_coast, self.new_density = float(max_coast), float(new_density)
        if max_age < 0 or min_hits < 0:
            raise ValueError(f"max_age and min_hits must be >= 0, got {max_age}, {min_hits}")
        if gate <= 0 or accel <= 0 or init_speed <= 0 or meas_floor < 0 or max_range <= 0:
            raise ValueError("gate, accel, init_speed, max_range must be > 0, meas_floor >= 0")
        self.max_age, self.min_hits, self.min_score = int(max_age), int(min_hits), min_score
        self.gate, self.accel, self.init_speed = float(gate), float(accel), float(init_speed)
        self.meas_floor = float(meas_floor)
        self.foot_sigma_u, self.foot_sigma_v = float(foot_sigma_u), float(foot_sigma_v)
        self.max_range, self.foot_offset = float(max_range), float(foot_offset)
        self.reset()

    def reset(self) -> None:
        """Forget all tracks; ids restart at 1 and the frame count at 0."""
        self.frame_count = 0
        self._next_id = 1
        self._x, self._P = np.zeros((0, 4)), np.zeros((0, 4, 4))
        self._ids = np.zeros(0, np.int64)
        self._hit_streak = np.zeros(0, np.int64)
        self._since_update = np.zeros(0, np.int64)
        self._boxes = np.zeros((0, 4))
        self._last_time = np.zeros(0)
        self.time = 0.0
        self.dropped: dict[str, int] = {}
        self.reported_ground = np.zeros((0, 2))
        self._model_key: tuple[float, float] | None = None
        self._new_key: float | None = None
        self._new_vals = (0.0, 0.0)
        self._model: tuple[np.ndarray, np.ndarray] = (np.eye(4), np.zeros((4, 4)))
        self.clear_views()

    def _keep(self, mask: np.ndarray) -> None:
        self._x, self._P, self._ids = self._x[mask], self._P[mask], self._ids[mask]
        self._hit_streak, self._since_update = self._hit_streak[mask], self._since_update[mask]
        self._boxes, self._last_time = self._boxes[mask], self._last_time[mask]

    def _predict(self, dt: float) -> None:
        key = (float(dt), self.accel)
        if self._model_key != key:  # the frame interval rarely changes: build F, Q once
            self._model_key, self._model = key, ground_cv_matrices(*key)
        if len(self._x):
            self._x, self._P = ground_predict(self._x, self._P, *self._model)

    def _in_view(self, sel: np.ndarray | None = None) -> np.ndarray:
        """``(k,)`` int: 1 where a track (of ``sel``, a boolean mask; all by default) is
        surely in view, so that a miss counts.

        The predicted position must project inside the image with its ``view_sigma``-std
        pixel ellipse (the position covariance through the projection's Jacobian) inside
        too, and the foot point above the bottom band where boxes are dropped as truncated.
        A coasting track whose prediction is only *perhaps* in view (near an edge, or
        uncertain after a long gap) is not charged a miss: a person just outside the image
        is not a missed detection.
        """
        assert self.view is not None
        v = self.view
        x, P2 = (
            (self._x, self._P[:, :2, :2]) if sel is None else (self._x[sel], self._P[sel, :2, :2])
        )
        if len(x) == 0:
            return np.zeros(0, np.int64)
        with np.errstate(invalid="ignore", divide="ignore"):
            uv, J = _project_ground_jacobian(v, x[:, :2])
            var = _ellipse_variance(J, P2)
            s = self.view_sigma * np.sqrt(np.maximum(var, 0.0))
            ok = (uv - s >= 0) & (uv + s < (v.width, v.height - 1.0))  # (k, 2): u, v
            inside = ok[:, 0] & ok[:, 1]
        rng = np.hypot(x[:, 0] - v.position[0], x[:, 1] - v.position[1])
        return (inside & (rng <= self.max_range)).astype(np.int64)

    def _cost(self, z: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Association cost and gate ``(n_det, n_trk)``.

        Pairs are first pre-gated by the Euclidean bound ``|ν|² <= gate · (tr P + tr R)``
        (``tr S`` bounds its largest eigenvalue, so no pair inside the Mahalanobis gate is
        lost); the Mahalanobis distance is computed for the remaining pairs only.
        """
        n, k = len(z), len(self._x)
        cost = np.full((n, k), np.inf)
        gated = np.zeros((n, k), bool)
        if n == 0 or k == 0:
            return cost, gated
        Pk = self._P[:, :2, :2]
        nu_x = z[:, 0, None] - self._x[None, :, 0]  # (n, k) each: contiguous, cheaper
        nu_y = z[:, 1, None] - self._x[None, :, 1]
        dist2 = nu_x**2 + nu_y**2
        tr = (Pk[:, 0, 0] + Pk[:, 1, 1])[None, :] + (R[:, 0, 0] + R[:, 1, 1])[:, None]
        di, ti = np.nonzero(dist2 <= self.gate * tr)
        if len(di) == 0:
            return cost, gated
        S = Pk[ti] + R[di]
        Sinv, det = inv2(S)
        v = np.empty((len(di), 2))
        v[:, 0], v[:, 1] = nu_x[di, ti], nu_y[di, ti]
        d2 = np.einsum("pi,pij,pj->p", v, Sinv, v)
        c = d2 + np.log(det)
        beats_new = c + _LOG_2PI_X2 < self._new_terms()[0]
        cost[di, ti] = c
        gated[di, ti] = (d2 <= self.gate) & beats_new
        return cost, gated

    def _new_cost(self) -> float:
        """Position cost (``d² + ln det S`` scale) at which a match is no likelier than a
        new person of density ``new_density`` per m²."""
        return self._new_terms()[1]

    def _new_terms(self) -> tuple[float, float]:
        """``-2 ln new_density`` and the new-person cost, recomputed only when
        ``new_density`` changes."""
        if self._new_key != self.new_density:
            neg2log = float(-2.0 * np.log(self.new_density))
            self._new_key, self._new_vals = self.new_density, (neg2log, neg2log - _LOG_2PI_X2)
        return self._new_vals

    def _birth(self, z: np.ndarray, R: np.ndarray, boxes: np.ndarray) -> None:
        n = len(z)
        if n == 0:
            return
        x = np.zeros((n, 4))
        x[:, :2] = z
        P = np.zeros((n, 4, 4))
        P[:, :2, :2] = R
        P[:, 2, 2] = P[:, 3, 3] = self.init_speed**2
        self._x, self._P = np.concatenate([self._x, x]), np.concatenate([self._P, P])
        self._ids = np.concatenate([self._ids, np.arange(self._next_id, self._next_id + n)])
        self._next_id += n
        self._hit_streak = np.concatenate([self._hit_streak, np.zeros(n, np.int64)])
        self._since_update = np.concatenate([self._since_update, np.zeros(n, np.int64)])
        self._boxes = np.concatenate([self._boxes, boxes])
        self._last_time = np.concatenate([self._last_time, np.full(n, self.time)])

    def _measurements(self, detections: Detections) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Rows of usable detections, their ground positions ``(n, 2)`` and noise ``(n, 2, 2)``."""
        rows = np.arange(len(detections))
        if self.min_score is not None:
            rows = rows[detections.scores >= self.min_score]
        m = self.measure(detections, rows)
        floor = self.meas_floor**2 * _EYE2
        if m.valid.all():
            return rows, m.xy, m.cov + floor
        return rows[m.valid], m.xy[m.valid], m.cov[m.valid] + floor

    def _match(self, detections: Detections, rows: np.ndarray, z: np.ndarray, R: np.ndarray):  # type: ignore[no-untyped-def]
        """``(detection, track)`` pairs (indices into ``rows`` and the tracks) and the
        unmatched detections; appearance variants override this."""
        cost, gated = self._cost(z, R)
        pairs, unmatched, _ = gated_assignment(cost, gated, self._new_cost())
        return pairs, unmatched

    def _update(self, pairs: np.ndarray, z: np.ndarray, R: np.ndarray, boxes: np.ndarray) -> None:
        d, t = pairs[:, 0], pairs[:, 1]
        self._x[t], self._P[t] = ground_update(self._x[t], self._P[t], z[d], R[d])
        self._since_update[t] = 0
        self._hit_streak[t] += 1
        self._boxes[t] = boxes[d]
        self._last_time[t] = self.time

    def step(self, detections: Detections, dt: float) -> TrackFrame:
        """Process one frame of detections, ``dt`` s after the previous one."""
        self.frame_count += 1
        self.time += float(dt)
        rows, z, R = self._measurements(detections)
        self._predict(dt)
        pairs, unmatched = self._match(detections, rows, z, R)
        missed = np.ones(len(self._x), bool)
        missed[pairs[:, 1]] = False
        if missed.any():
            self._since_update[missed] += self._in_view(missed)  # matched: reset below
        boxes = _take(detections.boxes, rows)
        det_of_track = np.full(len(self._x), -1, np.int64)
        if len(pairs):
            self._update(pairs, z, R, boxes)
            det_of_track[pairs[:, 1]] = rows[pairs[:, 0]]
        born = rows[unmatched] if len(unmatched) else _NO_ROWS
        if len(unmatched):
            self._birth(z[unmatched], R[unmatched], boxes[unmatched])
            det_of_track = np.concatenate([det_of_track, born])
        self._on_born(detections, born)
        shown = det_of_track >= 0
        if self.frame_count > self.min_hits:  # early frames report every matched track
            shown &= self._hit_streak >= self.min_hits
        out = TrackFrame(self._ids[shown], self._boxes[shown], det_of_track[shown])
        self.reported_ground = self._x[shown, :2]  # a copy (boolean index)
        alive = (self._since_update <= self.max_age) & (
            self.time - self._last_time <= self.max_coast
        )
        if not alive.all():
            self._keep(alive)
        return out

    def _on_born(self, detections: Detections, rows: np.ndarray) -> None:
        """Hook for subclasses keeping per-track state (called after :meth:`_birth`)."""
