"""The paper's Rao-Blackwellized particle filter (RBPF) tracker.

Each of ``n_particles`` particles is one data-association history; given it, every track is
a constant-velocity Kalman filter (:class:`trackers.rbpf_model.MotionModel`) with a gallery
(:mod:`trackers.gallery`). Per frame, for all particles at once:

1. every track is predicted by ``dt`` seconds;
2. detection ``j`` scores track ``t`` by the product of a spatial softmin (the paper's
   ``exp(-β d_M) / Σ exp(-β d_M)`` by default, or the tempered Gaussian
   ``exp(-β (d_M² + log|S|) / 2) / Σ``, gated at ``gate``) and the appearance softmin
   ``exp(-γ d_A) / Σ`` over candidate tracks (``d_A`` the distance to the track's closest
   gallery bin); a birth option scores like a track at Mahalanobis distance
   ``birth_distance`` (:class:`trackers.rbpf_model.AssociationModel`);
3. each particle draws an association, detection by detection in decreasing score order,
   from those scores normalized over the tracks still free plus birth
   (:func:`trackers.proposal.sample_options`), and its importance weight is multiplied
   by ``P / q``: the target ``P = Π_assigned p_D·N(z; Cx, S)·A · Π_births λ_b·N_b·A_b ·
   Π_missed (1 - p_D)`` over the proposal probability ``q``;
4. assigned tracks are updated (Kalman and gallery), unassigned detections become tentative
   tracks, a tentative track dies on its first miss, a confirmed one after ``max_age``
   missed frames;
5. the most likely particle — the one whose association history has the highest target
   probability ``Π_t P_t`` — reports its confirmed tracks, with output ids kept stable when
   that particle changes (:class:`trackers.output_ids.StableIds`);
6. particles are resampled (systematic) when the effective sample size drops below
   ``resample_threshold · n_particles``.

Particles that made the same choices share one stored *hypothesis* (``H <= n_particles``),
and hypotheses share their identical tracks: a hypothesis is a table of slots referring to
rows of one pool of distinct track states (:mod:`trackers.particles`). Prediction, gating
and appearance distances run once per pool row; an update writes one new row per distinct
(row, detection) pair, a birth one row per detection. So the cost of a frame grows with the
number of distinct tracks rather than with ``H`` times the tracks per hypothesis.
"""

from __future__ import annotations

import numpy as np

from trackers.arrays import flat_view
from trackers.base import Tracker
from trackers.gallery import GALLERY_KINDS, GallerySpec
from trackers.geometry import cxcywh_to_ltwh, ltwh_to_cxcywh
from trackers.kalman import CV_MEASURED, cv_update
from trackers.orientation import binning_edges, s2t_ratio
from trackers.output_ids import StableIds
from trackers.particles import ParticleTracks
from trackers.proposal import (
    branch,
    effective_sample_size,
    normalized_weights,
    sample_options,
    systematic_resample,
)
from trackers.rbpf_model import AssociationModel, MotionModel, PairScores
from trackers.registry import register_preset, register_tracker
from trackers.types import Detections, GallerySnapshot, TrackFrame

SPATIAL_SCORES: tuple[str, ...] = ("paper", "gaussian")
"""Forms of the spatial score (``spatial_score``)."""
_PRUNE_EVERY = 16  # frames between clean-ups of the label → output id map
_COMPACT_ROWS = 48  # pool rows (or twice the last live count) beyond which rows no
# hypothesis refers to are dropped


@register_tracker("rbpf")
class RBPFTracker(Tracker):
    """Rao-Blackwellized particle filter over data associations.

    Parameters
    ----------
    n_particles : int
        Number of association hypotheses ``n_p`` (paper: 20).
    use_position : bool
        Use the spatial score and its gate.
    use_appearance : bool
        Use the appearance softmin (needs ``Detections.features``; frames without
        features are associated on position alone).
    gallery : str
        Gallery kind: ``full``, ``mean``, ``random`` or ``orientation``.
    n_bins : int
        Bins ``L`` of ``random`` / ``orientation`` galleries (paper: 6).
    edges : sequence of float, optional
        Shared S2T bin edges (overrides ``n_bins`` and ``s2t_range``).
    s2t_range : tuple of float
        Range of the uniform default S2T edges.
    orientation_bins : str
        Default edges when ``edges`` is not given: ``"uniform"`` (``n_bins`` bins over
        ``s2t_range``) or ``"kmeans"`` (the shared k-means edges of
        :data:`trackers.orientation.KMEANS_EDGES`, 1 to 8 bins).
    budget : int
        Features kept per track by a ``full`` gallery.
    spatial_score : str
        ``"paper"`` (default): the paper's softmin over the Mahalanobis distance,
        ``exp(-β d_M)`` normalized over the detection's free candidate tracks and the birth;
        ``"gaussian"``: the tempered Gaussian softmin ``exp(-β (d_M² + log|S|) / 2)``, which
        also penalizes a track's own uncertainty so long-coasting tracks pull in fewer of
        their neighbours' detections.
    beta : float
        Spatial sharpness β.
    gamma : float
        Appearance sharpness γ (per unit of feature distance).
    gate : float
        Mahalanobis distance beyond which a detection cannot join a track.
    birth_distance : float
        Mahalanobis distance at which a birth scores like an association.
    birth_appearance : float
        Appearance-only trackers: feature distance ``τ_A`` at which a birth scores like an
        association (also the distance given to tracks without features).
    p_detect : float
        Detection probability ``p_D`` of the target likelihood.
    birth_prior : float
        Prior weight ``λ_b`` of a birth in the target likelihood.
    min_hits : int
        Consecutive hits before a track is confirmed and reported.
    max_age : int
        Missed frames after which a confirmed track dies.
    report_coasting : int
        Also report confirmed tracks missed for at most this many frames (predicted box).
    min_score : float, optional
        Ignore detections scoring below this.
    meas_pos, meas_size, accel, size_walk, init_vel : float
        Motion model (:class:`trackers.rbpf_model.MotionModel`), in box heights.
    resample_threshold : float
        Resample when the effective sample size drops below this fraction of ``n_p``.
    rng : numpy.random.Generator, optional
        The tracker's random stream (proposals, resampling, random gallery bins).
    """

    def __init__(
        self,
        n_particles: int = 20,
        use_position: bool = True,
        use_appearance: bool = True,
        gallery: str = "orientation",
        n_bins: int = 6,
        edges: tuple[float, ...] | None = None,
        s2t_range: tuple[float, float] = (-1.0, 1.0),
        orientation_bins: str = "uniform",
        budget: int = 100,
        spatial_score: str = "paper",
        beta: float = 1.0,
        gamma: float = 60.0,
        gate: float = 8.0,
        birth_distance: float = 4.0,
        birth_appearance: float = 0.7,
        p_detect: float = 0.5,
        birth_prior: float = 20.0,
        min_hits: int = 3,
        max_age: int = 30,
        report_coasting: int = 0,
        min_score: float | None = None,
        meas_pos: float = 0.05,
        meas_size: float = 0.08,
        accel: float = 2.0,
        size_walk: float = 0.1,
        init_vel: float = 0.5,
        resample_threshold: float = 0.5,
        rng: np.random.Generator | None = None,
    ) -> None:
        super().__init__(rng)
        _check_params(n_particles, use_position, use_appearance, gallery, spatial_score, p_detect)
        if min_hits < 1 or max_age < 0 or report_coasting < 0:
            raise ValueError("need min_hits >= 1, max_age >= 0 and report_coasting >= 0")
        self.n_particles = int(n_particles)
        if edges is None and orientation_bins != "uniform":
            edges = tuple(binning_edges(orientation_bins, n_bins).tolist())
        self.spec = GallerySpec(
            kind=gallery,
            n_bins=n_bins,
            edges=None if edges is None else tuple(edges),
            s2t_range=(float(s2t_range[0]), float(s2t_range[1])),
            budget=budget,
        )
        self.motion = MotionModel(meas_pos, meas_size, accel, size_walk, init_vel)
        self.assoc = AssociationModel(
            bool(use_position),
            bool(use_appearance),
            spatial_score,
            float(beta),
            float(gamma),
            float(gate),
            float(birth_distance),
            float(birth_appearance),
            float(p_detect),
            float(birth_prior),
        )
        self.min_hits, self.max_age = int(min_hits), int(max_age)
        self.report_coasting = int(report_coasting)
        self.min_score = min_score
        self.resample_threshold = float(resample_threshold)
        self._log_miss = np.log1p(-self.assoc.p_detect)
        self.reset()

    def reset(self) -> None:
        """Forget all tracks and hypotheses; ids and labels restart."""
        self.frame = 0
        self._state = ParticleTracks.empty(1, 8, self.spec, 0)
        self._hyp = np.zeros(self.n_particles, np.int64)
        self._log_w = np.full(self.n_particles, -np.log(self.n_particles))
        self._log_post = np.zeros(self.n_particles)
        self._next_label = 0
        self._live_rows = 0
        self._ids = StableIds()
        self._best = 0

    @property
    def n_hypotheses(self) -> int:
        """Distinct association hypotheses currently held by the particles."""
        return self._state.ref.shape[0]

    # ------------------------------------------------------------------ step
    def step(self, detections: Detections, dt: float) -> TrackFrame:
        """Advance one frame of ``dt`` seconds with this frame's detections."""
        if not dt > 0:
            raise ValueError(f"dt must be > 0 seconds, got {dt}")
        self.frame += 1
        rows = None
        if self.min_score is not None:
            rows = (detections.scores >= self.min_score).nonzero()[0]
            detections = detections.subset(rows)
        z = ltwh_to_cxcywh(detections.boxes)
        feats, slots = self._features(detections)
        pool = self._state.pool
        n = pool.n
        self.motion.predict_inplace(pool.x[:n], pool.P[:n], dt)
        pool.since[:n] += 1
        order = (-detections.scores).argsort(kind="stable")
        scores = self.assoc.scores(self._state, z, feats, self.motion, order)
        assign, log_q, pick = sample_options(scores.options, self.rng, rows=self._hyp)
        log_p = self._log_target(pick, scores)
        self._log_w += log_p - log_q
        self._log_post += log_p
        self._log_post -= np.maximum.reduce(self._log_post)
        parent, self._hyp, hyp_assign = branch(self._hyp, assign)
        if parent.tolist() != list(range(self.n_hypotheses)):  # not every one kept as is
            self._state = self._state.take(parent)
        matched = self._update(hyp_assign, z, feats, slots)
        matched = self._birth(hyp_assign, z, feats, slots, matched)
        self._kill()
        self._best = int(self._hyp[self._log_post.argmax()])
        out = self._report(matched[self._best], rows)
        self._resample()
        if pool.n > max(_COMPACT_ROWS, 2 * self._live_rows):
            self._state.compact()
            self._live_rows = self._state.pool.n
        return out

    def _features(self, detections: Detections) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Features and their gallery slots, or ``(None, None)`` without features."""
        feats = detections.features
        if feats is None:
            return None, None
        pool = self._state.pool
        if pool.dim != feats.shape[1]:
            if pool.dim != 0:
                raise ValueError(f"feature dimension changed from {pool.dim} to {feats.shape[1]}")
            self._state.pool = pool.with_feature_dim(self.spec, feats.shape[1])
        if self.spec.kind != "orientation" or detections.keypoints is None:
            return feats, self.spec.assign(np.full(len(detections), np.nan), self.rng)
        return feats, self.spec.assign(s2t_ratio(detections.keypoints), self.rng)

    def _log_target(self, pick: np.ndarray, scores: PairScores) -> np.ndarray:
        """Log target probability ``(n_p,)`` of each particle's drawn association: its
        options' factors (``p_D N A`` per assigned detection, ``λ_b N_b A_b`` per birth)
        times ``1 - p_D`` per missed track."""
        hyp = self._hyp
        n_d = len(scores.options.order)
        n_assigned = np.add.reduce(pick < scores.loglik.shape[0] - 1, axis=0)  # birth: last
        n_alive = np.add.reduce(self._state.ref >= 0, axis=1)
        factors = scores.loglik[pick, np.arange(n_d)[:, None], hyp]  # (N, n_p)
        return np.add.reduce(factors, axis=0) + (n_alive[hyp] - n_assigned) * self._log_miss

    def _update(
        self,
        assign: np.ndarray,
        z: np.ndarray,
        feats: np.ndarray | None,
        slots: np.ndarray | None,
    ) -> np.ndarray:
        """Update assigned tracks; return the detection each slot took ``(H, C)`` (-1).

        Each distinct (pool row, detection) pair is updated once, into a new pool row.
        """
        state = self._state
        pool, ref = state.pool, state.ref
        matched = np.empty(ref.shape, np.int64)
        matched.fill(-1)
        flat = np.flatnonzero(assign >= 0)
        if len(flat) == 0:
            return matched
        h, j = np.divmod(flat, assign.shape[1])
        at = h * ref.shape[1] + assign.reshape(-1)[flat]  # flat (hypothesis, slot)
        row = ref.ravel()[at]
        first, inverse = _distinct(row * len(z) + j, pool.n * len(z))
        src, det = row[first], j[first]
        start = pool.reserve(len(first))
        new = slice(start, pool.n)
        x, P = pool.x[src], pool.P[src]
        r = self.motion.measurement_var(x[:, 5:6])
        if not self.assoc.use_position:
            self._restart_far(x, P, z[det], r)
        x, P = cv_update(x, P, z[det], r)
        np.maximum(x[:, 4:6], 1.0, out=x[:, 4:6])
        pool.copy_rows(new, src)
        pool.x[new], pool.P[new] = x, P
        pool.hits[new] += 1
        pool.since[new] = 0
        if feats is not None and slots is not None:
            pool.add_features(new, feats[det], slots[det], self.spec)
        flat_view(ref)[at] = start + inverse
        flat_view(matched)[at] = j
        return matched

    def _restart_far(self, x: np.ndarray, P: np.ndarray, z: np.ndarray, r: np.ndarray) -> None:
        """Appearance-only association may jump anywhere: a detection beyond the spatial
        gate restarts the track's motion state (in place) instead of dragging the filter.

        ``S`` is diagonal (see :meth:`trackers.rbpf_model.MotionModel.innovations`).
        """
        s = P[:, CV_MEASURED, CV_MEASURED] + r
        diff = z - x[:, CV_MEASURED]
        far = (diff * (1.0 / s) * diff).sum(axis=1) > self.assoc.gate**2
        if far.any():
            x[far], P[far] = self.motion.initiate(z[far])

    def _birth(
        self,
        assign: np.ndarray,
        z: np.ndarray,
        feats: np.ndarray | None,
        slots: np.ndarray | None,
        matched: np.ndarray,
    ) -> np.ndarray:
        """Start a track per unassigned detection; return ``matched`` grown to the capacity.

        The hypotheses that start a track from the same detection share its pool row.
        """
        births = assign < 0
        if not births.any():
            return matched
        state = self._state
        pool = state.pool
        dets = np.logical_or.reduce(births, axis=0).nonzero()[0]
        start = pool.reserve(len(dets))
        new = slice(start, pool.n)
        labels = np.arange(self._next_label, self._next_label + len(dets))
        self._next_label += len(dets)
        pool.new_tracks(new, *self.motion.initiate(z[dets]), labels)
        if feats is not None and slots is not None:
            pool.start_galleries(new, feats[dets], slots[dets], self.spec)
        row_of = np.empty(len(z), np.int64)
        row_of[dets] = np.arange(start, pool.n)
        h, t = state.free_slots(births)
        if state.capacity != matched.shape[1]:
            grown = np.full(state.ref.shape, -1, np.int64)
            grown[:, : matched.shape[1]] = matched
            matched = grown
        j = births.nonzero()[1]
        state.ref[h, t] = row_of[j]
        matched[h, t] = j
        return matched

    def _kill(self) -> None:
        """Free the slots of tentative tracks missed this frame and of confirmed tracks
        missed for more than ``max_age`` frames."""
        state = self._state
        pool, ref = state.pool, state.ref
        hits, since = pool.hits, pool.since  # (rows beyond pool.n are never referred to)
        dead = ((hits < self.min_hits) & (since > 0)) | (since > self.max_age)
        alive = ref >= 0
        ref[alive & dead[np.maximum(ref, 0)]] = -1

    def _resample(self) -> None:
        """Resample on low ESS, then drop hypotheses no particle holds any more."""
        weights = normalized_weights(self._log_w)
        if effective_sample_size(weights) >= self.resample_threshold * self.n_particles:
            self._log_w = np.log(weights)
            return  # every hypothesis still has its particles; the best one is unchanged
        ancestors = systematic_resample(weights, self.rng)
        self._hyp = self._hyp[ancestors]
        self._log_post = self._log_post[ancestors]
        self._log_w = np.full(self.n_particles, -np.log(self.n_particles))
        held = np.bincount(self._hyp, minlength=self.n_hypotheses) > 0
        if not held.all():
            self._hyp = (held.cumsum() - 1)[self._hyp]
            self._state = self._state.take(held.nonzero()[0])
        self._best = int(self._hyp[self._log_post.argmax()])

    # ---------------------------------------------------------------- output
    def _shown(self, b: int, coasting: int | None) -> tuple[np.ndarray, np.ndarray]:
        """Slots and pool rows of hypothesis ``b``'s confirmed tracks (missed for at most
        ``coasting`` frames, if given)."""
        pool, ref = self._state.pool, self._state.ref[b]
        rows = np.maximum(ref, 0)
        keep = (ref >= 0) & (pool.hits[rows] >= self.min_hits)
        if coasting is not None:
            keep &= pool.since[rows] <= coasting
        slots = keep.nonzero()[0]
        return slots, ref[slots]

    def _report(self, matched: np.ndarray, rows: np.ndarray | None) -> TrackFrame:
        pool = self._state.pool
        show, prow = self._shown(self._best, self.report_coasting)
        boxes = cxcywh_to_ltwh(pool.x[prow[:, None], CV_MEASURED])
        ids = self._ids.assign(pool.label[prow], boxes)
        if self.frame % _PRUNE_EVERY == 0:  # labels no hypothesis holds never come back
            ref = self._state.ref
            self._ids.retain(pool.label[ref[ref >= 0]])
        det = matched[show]
        if rows is not None:  # detections were filtered: back to input rows
            det = np.where(det >= 0, rows[np.maximum(det, 0)], -1) if len(rows) else det
        return TrackFrame(ids, boxes, det)

    def gallery(self) -> GallerySnapshot:
        """Galleries of the most likely particle's confirmed tracks that have an output id.

        The most likely particle is the one that reports (step 5): these are the galleries
        built along its own association history, with its overall running means
        (``mean``, ``n_mean``).
        """
        pool = self._state.pool
        _, prow = self._shown(self._best, None)
        mapping = self._ids.mapping()
        ids = np.array([mapping.get(int(lab), -1) for lab in pool.label[prow]], np.int64)
        keep = ids >= 0
        prow, ids = prow[keep], ids[keep]
        return GallerySnapshot(
            track_ids=ids,
            bins=pool.bins(prow).astype(np.float32),
            counts=pool.gal_n[prow, :-1].copy(),
            last_boxes=cxcywh_to_ltwh(pool.x[prow][:, CV_MEASURED]),
            last_frames=self.frame - pool.since[prow],
            kind=self.spec.kind,
            mean=pool.gal[prow, -1].astype(np.float32),
            n_mean=pool.gal_n[prow, -1].copy(),
        )

    def gallery_spec(self) -> GallerySpec:
        """The representation of :meth:`gallery` (the tracker's own gallery kind and bins)."""
        return self.spec


def _distinct(key: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """Representatives and grouping of equal keys in ``[0, size)``.

    Returns
    -------
    first : ndarray, shape (U,), int64
        One position per distinct key (increasing).
    inverse : ndarray, shape (k,), int64
        Index into ``first`` of each position's key.
    """
    table = np.empty(size, np.int64)
    table[key] = np.arange(len(key))  # the last position of each key wins
    rep = table[key]
    is_rep = rep == np.arange(len(key))
    return is_rep.nonzero()[0], (is_rep.cumsum() - 1)[rep]


def _check_params(
    n_particles: int,
    use_position: bool,
    use_appearance: bool,
    gallery: str,
    spatial_score: str,
    p_detect: float,
) -> None:
    if n_particles < 1:
        raise ValueError(f"n_particles must be >= 1, got {n_particles}")
    if not (use_position or use_appearance):
        raise ValueError("at least one of use_position and use_appearance must be true")
    if gallery not in GALLERY_KINDS:
        raise ValueError(f"gallery must be one of {GALLERY_KINDS}, got {gallery!r}")
    if spatial_score not in SPATIAL_SCORES:
        raise ValueError(f"spatial_score must be one of {SPATIAL_SCORES}, got {spatial_score!r}")
    if not 0.0 < p_detect < 1.0:
        raise ValueError(f"p_detect must be in (0, 1), got {p_detect}")


register_preset("reid-mean", "rbpf", {"use_position": False, "gallery": "mean"})
register_preset("reid-ori", "rbpf", {"use_position": False, "gallery": "orientation"})
register_preset("pos-mean", "rbpf", {"use_position": True, "gallery": "mean"})
register_preset("pos-ori", "rbpf", {"use_position": True, "gallery": "orientation"})
