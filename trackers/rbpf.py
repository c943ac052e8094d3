"""The paper's Rao-Blackwellized particle filter (RBPF) tracker (DESIGN.md §1).

Each of ``n_particles`` particles is one data-association history; given it, every track is
a constant-velocity Kalman filter (:class:`trackers.rbpf_model.MotionModel`) with a gallery
(:mod:`trackers.gallery`). Per frame, for all particles at once:

1. every track is predicted by ``dt`` seconds;
2. detection ``j`` scores track ``t`` by the product of a spatial softmin (the tempered
   Gaussian likelihood, or the paper's ``exp(-β d_M)``, gated at ``gate``) and the
   appearance softmin ``exp(-γ d_A) / Σ`` over candidate tracks (``d_A`` the distance to
   the track's closest gallery bin); a birth option scores like a track at Mahalanobis
   distance ``birth_distance`` (:class:`trackers.rbpf_model.AssociationModel`);
3. each particle draws an association, detection by detection in decreasing score order,
   from those scores normalized over the tracks still free plus birth
   (:func:`trackers.proposal.sample_assignments`), and its importance weight is multiplied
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

Particles that made the same choices share one stored *hypothesis*: the state arrays hold
the ``H <= n_particles`` distinct hypotheses, and the cost of a frame grows with ``H``
rather than with ``n_particles`` when the scene is unambiguous.
"""

from __future__ import annotations

import numpy as np

from trackers.base import Tracker
from trackers.gallery import GALLERY_KINDS, GallerySpec, gallery_add
from trackers.geometry import cxcywh_to_ltwh, ltwh_to_cxcywh
from trackers.kalman import CV_H, kf_project, kf_update
from trackers.orientation import s2t_ratio
from trackers.output_ids import StableIds
from trackers.particles import ParticleTracks
from trackers.proposal import (
    branch,
    effective_sample_size,
    normalized_weights,
    sample_assignments,
    systematic_resample,
)
from trackers.rbpf_model import AssociationModel, MotionModel, PairScores
from trackers.registry import register_preset, register_tracker
from trackers.types import Detections, GallerySnapshot, TrackFrame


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
    budget : int
        Features kept per track by a ``full`` gallery.
    spatial : str
        ``"gaussian"`` (default): the tempered Gaussian likelihood
        ``exp(-β (d_M² + log|S|) / 2)``, which also penalizes a track's own uncertainty so
        long-coasting tracks do not pull in their neighbours' detections (it cut identity
        switches by about 60 % on the MOT15 tuning sequences at one particle);
        ``"mahalanobis"``: the paper's ``exp(-β d_M)``.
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
        budget: int = 100,
        spatial: str = "gaussian",
        beta: float = 1.0,
        gamma: float = 60.0,
        gate: float = 6.0,
        birth_distance: float = 4.5,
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
        _check_params(n_particles, use_position, use_appearance, gallery, spatial, p_detect)
        if min_hits < 1 or max_age < 0 or report_coasting < 0:
            raise ValueError("need min_hits >= 1, max_age >= 0 and report_coasting >= 0")
        self.n_particles = int(n_particles)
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
            spatial,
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
        self.reset()

    def reset(self) -> None:
        """Forget all tracks and hypotheses; ids and labels restart."""
        self.frame = 0
        self._state = ParticleTracks.empty(1, 8, self.spec, 0)
        self._hyp = np.zeros(self.n_particles, np.int64)
        self._log_w = np.full(self.n_particles, -np.log(self.n_particles))
        self._log_post = np.zeros(self.n_particles)
        self._next_label = 0
        self._ids = StableIds()
        self._best = 0

    @property
    def n_hypotheses(self) -> int:
        """Distinct association hypotheses currently held by the particles."""
        return self._state.alive.shape[0]

    # ------------------------------------------------------------------ step
    def step(self, detections: Detections, dt: float) -> TrackFrame:
        """Advance one frame of ``dt`` seconds with this frame's detections."""
        if not dt > 0:
            raise ValueError(f"dt must be > 0 seconds, got {dt}")
        self.frame += 1
        rows = np.arange(len(detections))
        if self.min_score is not None:
            rows = rows[detections.scores >= self.min_score]
            detections = detections.subset(rows)
        z = ltwh_to_cxcywh(detections.boxes)
        feats, slots = self._features(detections)
        s = self._state
        s.x, s.P = self.motion.predict(s.x, s.P, dt)
        s.since += s.alive
        scores = self.assoc.scores(s, z, feats, self.motion)
        order = np.argsort(-detections.scores, kind="stable")
        assign, log_q = sample_assignments(
            scores.logits, scores.birth_logit, order, self.rng, rows=self._hyp
        )
        log_p = self._log_target(assign, scores)
        self._log_w += log_p - log_q
        self._log_post += log_p
        self._log_post -= self._log_post.max()
        parent, self._hyp, hyp_assign = branch(self._hyp, assign)
        self._state = self._state.take(parent)
        matched = self._update(hyp_assign, z, feats, slots)
        matched = self._birth(hyp_assign, z, feats, slots, matched)
        self._kill()
        self._best = int(self._hyp[np.argmax(self._log_post)])
        out = self._report(matched[self._best], rows)
        self._resample()
        return out

    def _features(self, detections: Detections) -> tuple[np.ndarray | None, np.ndarray | None]:
        """Features and their gallery slots, or ``(None, None)`` without features."""
        feats = detections.features
        if feats is None:
            return None, None
        have = self._state.mean.shape[-1]
        if have != feats.shape[1]:
            if have != 0:
                raise ValueError(f"feature dimension changed from {have} to {feats.shape[1]}")
            self._state = self._state.with_feature_dim(self.spec, feats.shape[1])
        if detections.keypoints is None:
            s2t = np.full(len(detections), np.nan)
        else:
            s2t = s2t_ratio(detections.keypoints)
        return feats, self.spec.assign(s2t, self.rng)

    def _log_target(self, assign: np.ndarray, scores: PairScores) -> np.ndarray:
        """Log target probability ``(n_p,)`` of each particle's drawn association."""
        n_p = len(assign)
        hyp = self._hyp
        p, j = np.nonzero(assign >= 0)
        ll = scores.loglik[hyp[p], assign[p, j], j]
        out = np.bincount(p, weights=ll, minlength=n_p).astype(np.float64)
        out += np.where(assign < 0, scores.birth_loglik[hyp], 0.0).sum(axis=1)
        n_missed = self._state.alive[hyp].sum(axis=1) - (assign >= 0).sum(axis=1)
        return out + n_missed * np.log1p(-self.assoc.p_detect)

    def _update(
        self,
        assign: np.ndarray,
        z: np.ndarray,
        feats: np.ndarray | None,
        slots: np.ndarray | None,
    ) -> np.ndarray:
        """Update assigned tracks; return the detection each slot took ``(H, C)`` (-1)."""
        s = self._state
        matched = np.full(s.alive.shape, -1, np.int64)
        h, j = np.nonzero(assign >= 0)
        if len(h) == 0:
            return matched
        t = assign[h, j]
        R = self.motion.measurement_noise(s.x[h, t, 5])
        x, P = s.x[h, t], s.P[h, t]
        if not self.assoc.use_position:
            self._restart_far(x, P, z[j], R)
        s.x[h, t], s.P[h, t] = kf_update(x, P, z[j], CV_H, R)
        s.x[h, t, 4:6] = np.maximum(s.x[h, t, 4:6], 1.0)
        s.since[h, t] = 0
        s.hits[h, t] += 1
        s.last_frame[h, t] = self.frame
        s.confirmed[h, t] |= s.hits[h, t] >= self.min_hits
        matched[h, t] = j
        if feats is not None and slots is not None:
            gallery_add(s.gallery, (h, t), feats[j], slots[j], self.spec, unique=True)
        return matched

    def _restart_far(self, x: np.ndarray, P: np.ndarray, z: np.ndarray, R: np.ndarray) -> None:
        """Appearance-only association may jump anywhere: a detection beyond the spatial
        gate restarts the track's motion state (in place) instead of dragging the filter."""
        z_pred, S = kf_project(x, P, CV_H, R)
        diff = z - z_pred
        d2 = np.einsum("ki,ki->k", diff, np.linalg.solve(S, diff[..., None])[..., 0])
        far = d2 > self.assoc.gate**2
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
        """Start a track per unassigned detection; return ``matched`` grown to the capacity."""
        births = assign < 0
        if not births.any():
            return matched
        new = births.any(axis=0)
        labels = np.full(len(z), -1, np.int64)
        labels[new] = self._next_label + np.arange(new.sum())
        self._next_label += int(new.sum())
        s, h, t = self._state.free_slots(births)
        if s.capacity != matched.shape[1]:
            grown = np.full(s.alive.shape, -1, np.int64)
            grown[:, : matched.shape[1]] = matched
            matched = grown
        self._state = s
        j = np.nonzero(births)[1]
        s.x[h, t], s.P[h, t] = self.motion.initiate(z[j])
        s.alive[h, t] = True
        s.label[h, t] = labels[j]
        s.hits[h, t] = 1
        s.since[h, t] = 0
        s.confirmed[h, t] = self.min_hits <= 1
        s.last_frame[h, t] = self.frame
        s.clear_gallery(h, t)
        matched[h, t] = j
        if feats is not None and slots is not None:
            gallery_add(s.gallery, (h, t), feats[j], slots[j], self.spec, unique=True)
        return matched

    def _kill(self) -> None:
        s = self._state
        dead = (~s.confirmed & (s.since > 0)) | (s.since > self.max_age)
        s.alive &= ~dead

    def _resample(self) -> None:
        """Resample on low ESS, then drop hypotheses no particle holds any more."""
        weights = normalized_weights(self._log_w)
        if effective_sample_size(weights) < self.resample_threshold * self.n_particles:
            ancestors = systematic_resample(weights, self.rng)
            self._hyp = self._hyp[ancestors]
            self._log_post = self._log_post[ancestors]
            self._log_w = np.full(self.n_particles, -np.log(self.n_particles))
        else:
            self._log_w = np.log(weights)
        used, inverse = np.unique(self._hyp, return_inverse=True)
        self._hyp = inverse.reshape(-1).astype(np.int64)
        if len(used) < self._state.alive.shape[0]:
            self._state = self._state.take(used)
        self._best = int(self._hyp[np.argmax(self._log_post)])

    # ---------------------------------------------------------------- output
    def _report(self, matched: np.ndarray, rows: np.ndarray) -> TrackFrame:
        s, b = self._state, self._best
        show = np.flatnonzero(s.alive[b] & s.confirmed[b] & (s.since[b] <= self.report_coasting))
        boxes = cxcywh_to_ltwh(s.x[b, show][:, [0, 2, 4, 5]])
        ids = self._ids.assign(s.label[b, show], boxes)
        known = self._ids.known_labels()
        self._ids.forget(known[~np.isin(known, s.label[s.alive])])
        det = matched[show]
        det_rows = rows[np.maximum(det, 0)] if len(rows) else np.zeros(len(det), np.int64)
        return TrackFrame(ids, boxes, np.where(det >= 0, det_rows, -1))

    def gallery(self) -> GallerySnapshot:
        """Galleries of the most likely particle's confirmed tracks that have an output id."""
        s, b = self._state, self._best
        slots = np.flatnonzero(s.alive[b] & s.confirmed[b])
        mapping = self._ids.mapping()
        ids = np.array([mapping.get(int(lab), -1) for lab in s.label[b, slots]], np.int64)
        keep = ids >= 0
        slots, ids = slots[keep], ids[keep]
        return GallerySnapshot(
            track_ids=ids,
            bins=s.bins[b, slots].astype(np.float32),
            counts=s.counts[b, slots].copy(),
            last_boxes=cxcywh_to_ltwh(s.x[b, slots][:, [0, 2, 4, 5]]),
            last_frames=s.last_frame[b, slots].copy(),
            kind=self.spec.kind,
        )


def _check_params(
    n_particles: int,
    use_position: bool,
    use_appearance: bool,
    gallery: str,
    spatial: str,
    p_detect: float,
) -> None:
    if n_particles < 1:
        raise ValueError(f"n_particles must be >= 1, got {n_particles}")
    if not (use_position or use_appearance):
        raise ValueError("at least one of use_position and use_appearance must be true")
    if gallery not in GALLERY_KINDS:
        raise ValueError(f"gallery must be one of {GALLERY_KINDS}, got {gallery!r}")
    if spatial not in ("gaussian", "mahalanobis"):
        raise ValueError(f"spatial must be 'gaussian' or 'mahalanobis', got {spatial!r}")
    if not 0.0 < p_detect < 1.0:
        raise ValueError(f"p_detect must be in (0, 1), got {p_detect}")


register_preset("reid-mean", "rbpf", {"use_position": False, "gallery": "mean"})
register_preset("reid-ori", "rbpf", {"use_position": False, "gallery": "orientation"})
register_preset("pos-mean", "rbpf", {"use_position": True, "gallery": "mean"})
register_preset("pos-ori", "rbpf", {"use_position": True, "gallery": "orientation"})
