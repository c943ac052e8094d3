"""Synthetic appearance (re-ID) features with identity, viewing-angle and camera effects.

Model
-----
With ``D = dim`` and every random vector drawn from ``N(0, I / D)`` (norm close to 1):

- a population mean ``m`` shared by everyone (what all pedestrians have in common);
- per identity ``i`` a vector ``u_i`` and ``K = n_facets`` facet offsets ``v_{i,k}``, the
  facet for viewing direction ``θ_k = 2πk / K`` being
  ``f_{i,k} = m + separability · u_i + orientation_strength · v_{i,k}``;
- an observation at relative viewing angle ``a`` and time ``t`` interpolates linearly between
  the two facets around ``a`` on the circle, adds the identity's look drift
  ``drift · n_i(t)`` (a stationary Gaussian process with correlation time ``drift_time``,
  :mod:`simnet.sensing.drift`), the camera's colour/illumination shift ``camera_shift · s_c``
  (fixed per camera index ``c``) and view noise ``noise · ε`` (fresh per observation), and is
  normalised to unit length.

The random vectors are isotropic, or drawn from power-law spectra along the coordinate axes
(:mod:`simnet.sensing.spectrum`) whose participation ratios are ``identity_dim`` for what
a person looks like (``u_i``, ``v_{i,k}``, clutter looks) and ``effective_dim`` for how a look
varies (``n_i``, ``s_c``, ``ε``): real embeddings spread people over a few dominant
directions, which makes identities far easier to confuse than isotropic scatter of the same
norm in D dimensions. Every vector keeps an expected squared norm of 1, so all the strengths
stay norms relative to the shared mean ``m`` (which stays isotropic).

So ``separability`` sets how far identities are apart relative to what they share (the
expected cosine between two clean identities is about ``1 / (1 + separability²)``),
``orientation_strength`` how much the viewing angle changes a person's look (0: not at all),
``drift`` how far a person's look wanders over time (the errors of a real re-ID network that
persist over many frames: pose, lighting, partial occlusion, background), ``noise`` how noisy
single views are. Identity vectors and drift are pure functions of ``(seed, person_id)`` and
``(seed, person_id, time)``, so any number of model instances built with the same ``seed``
(one per camera, say) agree on every identity whatever order people are met in. The drift is
the person's, shared by every camera (their pose and state change over time whoever looks);
what differs between cameras is the viewing angle, the camera shift and the noise. Clutter
(person id < 0) gets the look of a fresh random person each time, without drift.

With ``drift = 0`` and ``effective_dim = identity_dim = None`` (the defaults) the model draws
exactly the same numbers as before the drift existed.

Two terms make identities as confusable as real people are; both are off by default (then
nothing changes, bit for bit) and on in the calibrated presets:

- **look-alikes** (``lookalike_clusters`` K > 0, ``lookalike_share`` λ): identities fall
  into K clusters (a pure function of ``(seed, person_id)``) and an identity vector is
  ``sqrt(1 - λ)·z_i + sqrt(λ)·c_k`` with ``c_k`` the cluster's centre (same spectrum and
  expected norm as ``z_i``), and so are its facet offsets (the cluster has its own facets):
  people in one cluster dress alike from every side, so the nearest other identity is much
  closer than in an isotropic Gaussian draw of the same spread (``1 - λ`` is the mixture's
  within-cluster spread);
- **occlusion mixing** (``occlusion_mix`` κ > 0): an observation whose box is covered by a
  fraction ``c`` (the camera model's ``1 - visibility``) becomes
  ``(1 - w)·x + w·y`` before the camera shift and noise, ``w = min(1, κ·c)``, where ``y``
  is the clean look of the occluding person (when known) or a fresh background look;
- **look-alike sway** (``lookalike_sway`` σ > 0): what sets a person apart from their
  look-alikes fades and returns over time (pose, resolution, lighting hide or show the
  details): the clean look gains ``σ·g_i(t)·δ_i``, with ``δ_i`` the person's own part of
  the identity vector (``sqrt(1 - λ)·separability·z_i``; all of it without clusters) and
  ``g_i`` a scalar Gaussian process of unit variance with correlation time ``drift_time``.
  A person's variation then lies along the directions that separate them from their
  look-alikes, as in real features.

The relative viewing angle is the person's heading minus the bearing from the camera to the
person (rad): 0 means the camera sees the person's back, ``π`` their front.
"""

from __future__ import annotations

import numpy as np

from simnet.sensing.drift import DriftTable
from simnet.sensing.spectrum import look_scales

_CAMERA_STREAM = 1
_IDENTITY_STREAM = 2
_POPULATION_STREAM = 3
_DRIFT_STREAM = 4
_CLUSTER_STREAM = 5
_SWAY_STREAM = 6
_JITTER_STREAM = 7


class AppearanceModel:
    """Identity- and view-dependent unit feature vectors.

    Parameters
    ----------
    dim : int
        Feature dimension D.
    n_facets : int
        Number of viewing directions with their own embedding per identity (>= 1).
    orientation_strength : float
        Norm of the per-facet offsets relative to the shared mean (0 = view does not matter).
    separability : float
        Norm of the identity vector relative to the shared mean.
    noise : float
        Norm of the per-observation noise relative to the shared mean.
    camera_shift : float
        Norm of the per-camera shift relative to the shared mean.
    rng : numpy.random.Generator
        Stream of the per-observation noise and of clutter looks.
    seed : int, optional
        Seed of the identity, population and camera vectors. Give the same seed to every
        instance that must agree on identities; drawn from ``rng`` when omitted.
    mirror_symmetric : bool
        Look depends on ``|a|`` only: the ``n_facets`` facets are spread over [0, π] from
        back to front, so a person's left and right profiles look the same (as clothing
        mostly does; and the S2T descriptor cannot tell them apart either).
    drift : float
        Norm of the temporally correlated per-identity drift relative to the shared mean
        (0 = none; then :meth:`features` needs no time).
    drift_time : float
        Correlation time of the drift, s (exponential covariance: correlation ``e^{-1}`` at
        this lag).
    effective_dim : float, optional
        Participation ratio, in ``(1, dim]``, of the spectrum of the look variation (drift,
        noise, camera shift); None is isotropic.
    identity_dim : float, optional
        Participation ratio of the spectrum of the identity and facet vectors; None takes
        ``effective_dim``.
    lookalike_clusters : int
        Number K of look-alike clusters of identities (0 = none).
    lookalike_share : float
        Share λ in [0, 1) of an identity vector's variance that its cluster centre gives.
    occlusion_mix : float
        κ: an observation covered by a fraction ``c`` mixes in ``min(1, κ c)`` of the
        occluder's (or background's) look (0 = none).
    lookalike_sway : float
        σ: time-correlated scaling of a person's own (within-cluster) identity part
        (0 = none).
    jitter : float
        Norm of a second, fast per-identity drift relative to the shared mean (pose, gait
        phase and framing, which change within a second; 0 = none): like the drift, with
        its own stream and correlation time ``jitter_time``.
    jitter_time : float
        Correlation time of the jitter, s.
    """

    def __init__(
        self,
        dim: int = 128,
        n_facets: int = 8,
        orientation_strength: float = 0.5,
        separability: float = 1.0,
        noise: float = 0.2,
        camera_shift: float = 0.1,
        rng: np.random.Generator | None = None,
        *,
        seed: int | None = None,
        mirror_symmetric: bool = False,
        drift: float = 0.0,
        drift_time: float = 5.0,
        effective_dim: float | None = None,
        identity_dim: float | None = None,
        lookalike_clusters: int = 0,
        lookalike_share: float = 0.0,
        occlusion_mix: float = 0.0,
        lookalike_sway: float = 0.0,
        jitter: float = 0.0,
        jitter_time: float = 0.5,
    ) -> None:
        if dim < 1 or n_facets < 1:
            raise ValueError(f"dim and n_facets must be >= 1, got {dim}, {n_facets}")
        for name, value in (
            ("orientation_strength", orientation_strength),
            ("separability", separability),
            ("noise", noise),
            ("camera_shift", camera_shift),
            ("drift", drift),
            ("jitter", jitter),
        ):
            if value < 0:
                raise ValueError(f"{name} must be >= 0, got {value}")
        if (
            lookalike_clusters < 0
            or not 0.0 <= lookalike_share < 1.0
            or occlusion_mix < 0
            or lookalike_sway < 0
        ):
            raise ValueError(
                "need lookalike_clusters >= 0, 0 <= lookalike_share < 1, occlusion_mix >= 0, "
                f"lookalike_sway >= 0; got {lookalike_clusters}, {lookalike_share}, "
                f"{occlusion_mix}, {lookalike_sway}"
            )
        self.lookalike_clusters = int(lookalike_clusters)
        self.lookalike_share = float(lookalike_share) if lookalike_clusters else 0.0
        self.occlusion_mix = float(occlusion_mix)
        self.lookalike_sway = float(lookalike_sway)
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.mirror_symmetric = bool(mirror_symmetric)
        if self.mirror_symmetric and n_facets < 2:
            raise ValueError("a mirror-symmetric model needs n_facets >= 2")
        self.seed = int(seed) if seed is not None else int(self.rng.integers(2**62))
        self.dim = int(dim)
        self.n_facets = int(n_facets)
        self.orientation_strength = float(orientation_strength)
        self.separability = float(separability)
        self.noise = float(noise)
        self.camera_shift = float(camera_shift)
        self.drift = float(drift)
        self.drift_time = float(drift_time)
        if self.drift_time <= 0 or jitter_time <= 0:
            raise ValueError(
                f"drift_time and jitter_time must be > 0, got {drift_time}, {jitter_time}"
            )
        self.jitter, self.jitter_time = float(jitter), float(jitter_time)
        self.effective_dim = None if effective_dim is None else float(effective_dim)
        id_dim = effective_dim if identity_dim is None else identity_dim
        self.identity_dim = None if id_dim is None else float(id_dim)
        # None: the isotropic 1/sqrt(D) of every draw, computed exactly as before
        self._scales = None if effective_dim is None else look_scales(self.dim, effective_dim)
        self._id_scales = None if id_dim is None else look_scales(self.dim, id_dim)
        scales = look_scales(self.dim, None) if self._scales is None else self._scales
        self._drift = DriftTable(scales, self.drift_time) if self.drift > 0 else None
        self._sway = DriftTable(np.ones(1), self.drift_time) if self.lookalike_sway > 0 else None
        self._jitter = DriftTable(scales, self.jitter_time) if self.jitter > 0 else None
        self._own = np.zeros((0, dim), np.float32)  # δ_i by row, only with the sway
        pop = np.random.default_rng([self.seed, _POPULATION_STREAM])
        self._mean = pop.standard_normal(self.dim) / np.sqrt(self.dim)
        self._rows: dict[int, int] = {}
        self._keys = np.zeros(0, np.int64)  # known ids, sorted
        self._key_rows = np.zeros(0, np.int64)  # their table rows
        self._facets = np.zeros((0, self.n_facets, self.dim), np.float32)
        self._n = 0
        self._cameras: dict[int, np.ndarray] = {}

    # --- identity tables ------------------------------------------------------------------

    def _shape(self, z: np.ndarray) -> np.ndarray:
        """Standard normal draws ``(..., D)`` scaled by the identity spectrum (unit norm)."""
        if self._id_scales is None:
            return z * (1.0 / np.sqrt(self.dim))
        return z * self._id_scales

    def _draw_identity(self, person_id: int) -> tuple[np.ndarray, np.ndarray]:
        """Facets ``(n_facets, D)`` of one identity and its own identity part ``δ_i`` ``(D,)``."""
        g = np.random.default_rng([self.seed, _IDENTITY_STREAM, person_id])
        u = self._shape(g.standard_normal(self.dim))
        v = self._shape(g.standard_normal((self.n_facets, self.dim)))
        if self.lookalike_share > 0:
            cu, cv = self.cluster_centre(self.cluster_of(person_id))
            a, b = np.sqrt(1.0 - self.lookalike_share), np.sqrt(self.lookalike_share)
            own = a * self.separability * u
            u, v = a * u + b * cu, a * v + b * cv
            facets = self._mean + self.separability * u + self.orientation_strength * v
            return facets, own
        own = self.separability * u
        return self._mean + own + self.orientation_strength * v, own

    def cluster_of(self, person_id: int) -> int:
        """Look-alike cluster (0 … K-1) of identity ``person_id`` (needs K > 0)."""
        g = np.random.default_rng([self.seed, _CLUSTER_STREAM, 0, int(person_id)])
        return int(g.integers(self.lookalike_clusters))

    def cluster_centre(self, cluster: int) -> tuple[np.ndarray, np.ndarray]:
        """Centre of a look-alike cluster: identity ``(D,)`` and facets ``(n_facets, D)``.

        Drawn like an identity's own vectors (identity spectrum, expected squared norm 1).
        """
        g = np.random.default_rng([self.seed, _CLUSTER_STREAM, 1, int(cluster)])
        return self._shape(g.standard_normal(self.dim)), self._shape(
            g.standard_normal((self.n_facets, self.dim))
        )

    def _row(self, person_id: int) -> int:
        row = self._rows.get(person_id)
        if row is None:
            if self._n == len(self._facets):
                grown = np.zeros((max(16, 2 * self._n), self.n_facets, self.dim), np.float32)
                grown[: self._n] = self._facets[: self._n]
                self._facets = grown
                if self._sway is not None:
                    own = np.zeros((len(grown), self.dim), np.float32)
                    own[: self._n] = self._own[: self._n]
                    self._own = own
            self._facets[self._n], own_part = self._draw_identity(person_id)
            if self._drift is not None:
                g = np.random.default_rng([self.seed, _DRIFT_STREAM, person_id])
                self._drift.set_row(self._n, g)
            if self._jitter is not None:
                g = np.random.default_rng([self.seed, _JITTER_STREAM, person_id])
                self._jitter.set_row(self._n, g)
            if self._sway is not None:
                self._own[self._n] = own_part
                self._sway.set_row(
                    self._n, np.random.default_rng([self.seed, _SWAY_STREAM, person_id])
                )
            row = self._rows[person_id] = self._n
            self._n += 1
        return row

    def rows(self, person_ids: np.ndarray) -> np.ndarray:
        """Table rows ``(n,)`` of identities ``person_ids`` (>= 0), adding unknown ones."""
        ids = np.asarray(person_ids, dtype=np.int64).reshape(-1)
        if len(self._keys):
            pos = np.minimum(np.searchsorted(self._keys, ids), len(self._keys) - 1)
            known = self._keys[pos] == ids
        else:
            pos, known = np.zeros(len(ids), np.int64), np.zeros(len(ids), bool)
        if not known.all():
            for pid in np.unique(ids[~known]):
                self._row(int(pid))
            self._keys = np.fromiter(sorted(self._rows), np.int64, len(self._rows))
            self._key_rows = np.array([self._rows[int(k)] for k in self._keys], np.int64)
            pos = np.searchsorted(self._keys, ids)
        return self._key_rows[pos]

    def facets(self, person_id: int) -> np.ndarray:
        """Noise-free, un-normalised facet embeddings ``(n_facets, D)`` of one identity."""
        if person_id < 0:
            raise ValueError("clutter (person_id < 0) has no fixed facets")
        row = self._row(int(person_id))  # may grow the table: index it afterwards
        return self._facets[row].astype(np.float64)

    def camera_vector(self, camera_index: int) -> np.ndarray:
        """Shift ``(D,)`` added to every observation of camera ``camera_index``."""
        vec = self._cameras.get(camera_index)
        if vec is None:
            g = np.random.default_rng([self.seed, _CAMERA_STREAM, int(camera_index)])
            if self._scales is None:
                vec = self.camera_shift * g.standard_normal(self.dim) / np.sqrt(self.dim)
            else:
                vec = self.camera_shift * g.standard_normal(self.dim) * self._scales
            vec = vec.astype(np.float32)
            self._cameras[camera_index] = vec
        return vec

    # --- observations ---------------------------------------------------------------------

    def clean(self, person_ids: np.ndarray, view_angle: np.ndarray) -> np.ndarray:
        """Noise-free interpolated embeddings ``(n, D)`` float32 (not normalised)."""
        rows = self.rows(person_ids)
        return self._interpolate(self._facets, rows, view_angle)

    def _interpolate(
        self, table: np.ndarray, rows: np.ndarray, view_angle: np.ndarray
    ) -> np.ndarray:
        """Facet rows ``table[rows]`` ``(n, n_facets, D)`` interpolated at the view angles."""
        angle = np.asarray(view_angle, dtype=np.float64)
        if self.mirror_symmetric:
            return self._clean_mirrored(table, rows, angle)
        pos = np.mod(angle, 2 * np.pi)
        pos = pos * (self.n_facets / (2 * np.pi))
        k0 = np.floor(pos).astype(np.int64) % self.n_facets
        w = (pos - np.floor(pos)).astype(np.float32)[:, None]
        k1 = (k0 + 1) % self.n_facets
        f0 = table[rows, k0]
        return f0 + w * (table[rows, k1] - f0)

    def _clean_mirrored(
        self, table: np.ndarray, rows: np.ndarray, view_angle: np.ndarray
    ) -> np.ndarray:
        """Facets spread over [0, π] of ``|a|``: left and right profiles look the same."""
        a = np.abs(np.mod(view_angle + np.pi, 2 * np.pi) - np.pi)  # in [0, π]
        pos = a * ((self.n_facets - 1) / np.pi)
        k0 = np.minimum(np.floor(pos).astype(np.int64), self.n_facets - 2)
        w = (pos - k0).astype(np.float32)[:, None]
        f0 = table[rows, k0]
        return f0 + w * (table[rows, k0 + 1] - f0)

    def drift_vectors(self, person_ids: np.ndarray, time: np.ndarray | float) -> np.ndarray:
        """Unscaled drift ``n_i(t)`` ``(n, D)`` float32 of identities ``person_ids`` (>= 0).

        ``time`` (s) is an array ``(n,)`` or one time for all. Zero vectors when ``drift`` is 0.
        """
        ids = np.asarray(person_ids, dtype=np.int64).reshape(-1)
        t = self._times(time, len(ids))
        if self._drift is None:
            return np.zeros((len(ids), self.dim), np.float32)
        return self._drift(self.rows(ids), t)

    @staticmethod
    def _times(time: np.ndarray | float | None, n: int) -> np.ndarray:
        """Observation times ``(n,)`` s from an array or a scalar."""
        if time is None:
            raise ValueError("an appearance model with drift > 0 needs observation times")
        t = np.asarray(time, dtype=np.float64)
        if t.ndim == 0:
            return np.full(n, float(t))
        t = t.reshape(-1)
        if len(t) != n:
            raise ValueError(f"{n} person ids but {len(t)} times")
        return t

    def features(
        self,
        person_ids: np.ndarray,
        view_angle: np.ndarray,
        camera_index: int = 0,
        time: np.ndarray | float | None = None,
        covered: np.ndarray | None = None,
        occluder: np.ndarray | None = None,
    ) -> np.ndarray:
        """Observed features.

        Parameters
        ----------
        person_ids : ndarray, shape (n,), int
            Identity behind each observation; negative for clutter.
        view_angle : ndarray, shape (n,)
            Relative viewing angle, rad (person heading minus bearing from the camera;
            0 = back view). Ignored for clutter.
        camera_index : int
            Which camera's colour shift applies.
        time : ndarray, shape (n,), or float, optional
            Observation time(s), s (simulated time: the same clock for every camera).
            Required when ``drift > 0``, ignored otherwise.
        covered : ndarray, shape (n,), optional
            Covered fraction of each box in [0, 1] (``1 - visibility``); used when
            ``occlusion_mix > 0``, else ignored.
        occluder : ndarray, shape (n,), int, optional
            Identity of the person covering each box (< 0 or omitted: background).

        Returns
        -------
        ndarray, shape (n, D), float32
            Unit-norm features.
        """
        ids = np.asarray(person_ids, dtype=np.int64).reshape(-1)
        angle = np.asarray(view_angle, dtype=np.float64).reshape(-1)
        if len(angle) != len(ids):
            raise ValueError(f"{len(ids)} person ids but {len(angle)} view angles")
        n = len(ids)
        raw = np.empty((n, self.dim), np.float32)
        real = ids >= 0
        if real.any():
            raw[real] = self.clean(ids[real], angle[real])
            if self._drift is not None:
                t = self._times(time, n)
                drift = self._drift(self.rows(ids[real]), t[real])
                raw[real] += np.float32(self.drift) * drift
            if self._jitter is not None:
                t = self._times(time, n)
                raw[real] += np.float32(self.jitter) * self._jitter(self.rows(ids[real]), t[real])
            if self._sway is not None:
                t = self._times(time, n)
                raw[real] += self._sway_term(ids[real], angle[real], t[real])
        n_clutter = int(n - real.sum())
        if n_clutter:
            fresh = self.rng.standard_normal((n_clutter, self.dim))
            if self._id_scales is None:
                fresh = fresh / np.sqrt(self.dim)
            else:
                fresh = fresh * self._id_scales
            raw[~real] = self._mean + self.separability * fresh
        if self.occlusion_mix > 0 and covered is not None and n:
            self._mix_occluders(raw, ids, angle, covered, occluder)
        raw += self.camera_vector(camera_index)
        if self.noise > 0 and n:
            eps = self.rng.standard_normal((n, self.dim), dtype=np.float32)
            if self._scales is None:
                raw += np.float32(self.noise / np.sqrt(self.dim)) * eps
            else:
                raw += (self.noise * self._scales).astype(np.float32) * eps
        norm = np.sqrt(np.einsum("ij,ij->i", raw, raw))[:, None]
        raw /= np.maximum(norm, np.float32(1e-12))
        return raw

    def _sway_term(self, ids: np.ndarray, angle: np.ndarray, t: np.ndarray) -> np.ndarray:
        """``σ·g_i(t)·δ_i`` ``(n, D)`` float32 of identities ``ids`` (>= 0)."""
        rows = self.rows(ids)
        g = self._sway(rows, t)  # (n, 1): unit-variance scalar process per identity
        return (np.float32(self.lookalike_sway) * g) * self._own[rows]

    def _mix_occluders(
        self,
        raw: np.ndarray,
        ids: np.ndarray,
        angle: np.ndarray,
        covered: np.ndarray,
        occluder: np.ndarray | None,
    ) -> None:
        """Mix the occluder's (or a background) look into covered rows of ``raw``, in place."""
        c = np.clip(np.asarray(covered, dtype=np.float64).reshape(-1), 0.0, 1.0)
        if len(c) != len(ids):
            raise ValueError(f"{len(ids)} person ids but {len(c)} covered fractions")
        w = np.minimum(1.0, self.occlusion_mix * c)
        mix = np.flatnonzero(w > 0)
        if len(mix) == 0:
            return
        occ = np.full(len(ids), -1, np.int64)
        if occluder is not None:
            occ = np.asarray(occluder, dtype=np.int64).reshape(-1)
        other = np.empty((len(mix), self.dim), np.float32)
        known = occ[mix] >= 0
        if known.any():
            other[known] = self.clean(occ[mix][known], angle[mix][known])
        n_bg = int((~known).sum())
        if n_bg:
            fresh = self._shape(self.rng.standard_normal((n_bg, self.dim)))
            other[~known] = self._mean + self.separability * fresh
        wm = w[mix].astype(np.float32)[:, None]
        raw[mix] = (1.0 - wm) * raw[mix] + wm * other
