"""Scenario section ``fusion``: what each node shares, how often, and how it associates."""

from __future__ import annotations

import itertools
from typing import Literal

from pydantic import Field, field_validator, model_validator

from simnet.configbase import Section
from simnet.fusion.dissemination import (
    BroadcastDissemination,
    DisseminationConfig,
    dissemination_from,
)
from trackers.ground_sort import CHI2_99_2DOF
from trackers.orientation import KMEANS_EDGES

Policy = Literal[
    "none", "detections", "full", "mean", "random", "orientation", "positions", "central"
]
POLICIES: tuple[str, ...] = (
    "none",
    "detections",
    "full",
    "mean",
    "random",
    "orientation",
    "positions",
    "central",
)


class CentralConfig(Section):
    """The fusion centre of the ``central`` policy and its multi-camera tracker.

    Every node sends each frame's detections to the centre, which tracks them ``lag_s``
    after they were taken, in time order (``trackers.multicam.MultiCameraTracker``);
    detections arriving later than that are dropped as late. Tracklets are linked into
    identities with the section's association settings (``match_threshold``, ``gamma``,
    ``bin_distance``, ``bin_prior``, ``bins``/``edges``, ``min_track_features``,
    ``time_gating``); ground positions gate when the nodes track on the ground plane
    (``central.gate``, default ``position_gate``; ``position_accel``, ``max_walk_speed``).
    """

    node: str | None = Field(
        None, description="sensor id of the fusion centre (default: the first sensor)"
    )
    lag_s: float = Field(
        1.0,
        ge=0,
        description="the centre tracks a frame this long after it was taken (reorder "
        "buffer); detections arriving later are dropped as late, s",
    )
    max_distance: float = Field(
        1.0,
        gt=0,
        description="largest appearance distance (L2 to the closest bin) of a "
        "detection continuing a tracklet",
    )
    app_weight: float = Field(1.0, ge=0, description="weight of appearance in that cost")
    min_iou: float = Field(0.2, ge=0, le=1, description="least IoU of an image-plane continuation")
    max_gap_s: float = Field(
        1.0, gt=0, description="an image tracklet unseen longer in its camera ends, s"
    )
    max_coast_s: float = Field(
        3.0, gt=0, description="a ground tracklet unseen longer by every camera ends, s"
    )
    gate: float | None = Field(
        None,
        gt=0,
        description="squared Mahalanobis gate of a ground continuation; null = position_gate",
    )


class RegistrationConfig(Section):
    """Sensor registration of position-gated association (simnet/fusion/registration.py).

    Each receiver estimates, per sender, the 2-D offset between the sender's ground frame
    and its own (the difference of the two platforms' GNSS biases) from confidently matched
    track pairs, and gates the sender's positions shifted by it, with the offset's
    uncertainty in place of both platforms' bias variance. Off by default.
    """

    enabled: bool = Field(False, description="estimate and apply the relative offsets")
    bias_sigma: float | None = Field(
        None,
        ge=0,
        description="stationary std per horizontal axis of every platform's slowly varying "
        "ground-frame error (the offset's prior and process noise), m (null = each "
        "platform's configured pose_error.bias_sigma)",
    )
    bias_tau: float | None = Field(
        None,
        gt=0,
        description="time constant of every platform's bias, s "
        "(null = each platform's configured pose_error.bias_tau, or 60 s when only "
        "bias_sigma is known)",
    )
    gate: float = Field(
        CHI2_99_2DOF,
        gt=0,
        description="squared Mahalanobis gate of a pair's innovation against the offset",
    )
    min_pairs: int = Field(
        5, ge=1, description="accepted pairs before a sender's offset is applied"
    )
    adapt: bool = Field(
        False,
        description="scale the registered pairs' covariance to their normalized "
        "innovations (innovation-based adaptive estimation), between scale_min and 1",
    )
    scale_min: float = Field(0.1, gt=0, le=1, description="smallest covariance scale of adapt")
    memory: float = Field(
        200.0, gt=0, description="pairs the covariance scale of adapt averages over"
    )
    source: Literal["labels", "matches", "consensus"] = Field(
        "labels",
        description="pairs measured at each association: labels = every own and sender's "
        "track united under one global label (this association's matches included); "
        "matches = this association's matches only; consensus = the pairs near the mode "
        "of all current pairs' position differences over window_s (no association "
        "needed: for position-only association). Either way both must have been updated "
        "within overlap_s of each other",
    )
    bandwidth: float = Field(
        1.0, gt=0, description="kernel bandwidth of the consensus of source consensus, m"
    )
    window_s: float = Field(
        10.0, gt=0, description="differences of this many seconds form the consensus, s"
    )
    max_offset: float = Field(
        10.0, gt=0, description="longest position difference the consensus considers, m"
    )


class FusionConfig(Section):
    """Decentralized fusion.

    Every ``period_frames`` frames a node broadcasts the galleries of its current tracks
    (``policy``), and associates its own tracks with the galleries it has received since,
    uniting global labels of matched pairs.
    """

    policy: Policy = Field(
        "orientation",
        description="none | detections (every detection's feature to the neighbours, who "
        "rebuild orientation galleries per sender track: not centralized) | full | mean | "
        "random | orientation gallery | positions (ground-plane states only, no features: "
        "needs ground-frame trackers) | central (every detection to one fusion centre "
        "running one multi-camera tracker: the centralized reference; see fusion.central)",
    )
    period_frames: int = Field(10, gt=0, description="send and associate every T frames")
    batch_jitter: Literal["auto", "none", "phase", "random"] = Field(
        "auto",
        description="when in each period of T frames a node runs its batch: none = at frames "
        "that are multiples of T (every node at once); phase = at a per-node offset drawn "
        "once, uniform in 0..T-1 frames; random = at an offset drawn anew for every period; "
        "auto = random on a shared radio channel (network.medium.kind: shared), where "
        "synchronised batches collide, else none. Offsets come from the node's fusion stream",
    )
    precision: Literal["fp32", "fp16", "int8"] = Field(
        "fp16", description="feature precision on the wire (int8: one fp32 scale per vector)"
    )
    bins: int = Field(6, ge=1, le=64, description="L for orientation and random galleries")
    edges: list[float] | None = Field(
        None, description="explicit shared S2T bin edges (overrides bins and s2t_range)"
    )
    s2t_range: tuple[float, float] = Field(
        (-1.0, 1.0), description="range of the L uniform S2T bins of orientation galleries"
    )
    bin_edges: Literal["uniform", "kmeans"] = Field(
        "uniform",
        description="S2T edges of orientation galleries when edges is not given: uniform "
        "(L bins over s2t_range) | kmeans (the shared k-means edges of "
        "trackers.orientation.KMEANS_EDGES, L <= 8)",
    )
    full_budget: int = Field(
        200, ge=1, le=65535, description="features kept per track by a full gallery"
    )
    feature_dim: int | None = Field(
        None, ge=1, description="send only the first d feature components (None = all)"
    )
    updated_only: bool = Field(
        True,
        description="send only tracks updated since the previous send (receivers cache "
        "galleries, so unchanged ones need not be repeated)",
    )
    refresh_every: int = Field(
        10,
        ge=0,
        description="every n-th batch resends every own track seen within cache_ttl_s, so "
        "nodes that were cut off (loss, partitions, restarts) catch up; 0 = never",
    )
    top_k: int | None = Field(
        None, ge=1, description="send at most the k most recently updated tracks"
    )
    max_track_age: int = Field(
        100, ge=0, description="tracks unseen for this many frames are no longer sent"
    )
    cache_ttl_s: float = Field(
        300.0, gt=0, description="received galleries are kept this long after last seen, s"
    )
    min_track_features: int = Field(
        5, ge=1, description="tracks with fewer features are neither sent nor associated"
    )
    match_threshold: float = Field(
        0.5,
        gt=0,
        description="largest gallery distance accepted as the same person "
        "(RMS over bins for mean/orientation galleries, nearest pair for full/random)",
    )
    gamma: float = Field(1.0, gt=0, description="γ of the affinity exp(-γ·d)")
    bin_distance: Literal["paper", "weighted"] = Field(
        "paper",
        description="distance of binned galleries: paper = L2 over shared bins "
        "(trackers.gallery.cross_distance, as RMS per bin); weighted = inverse-variance "
        "weighted bins shrunk towards the means (trackers.association.weighted_bin_distance)",
    )
    bin_prior: float = Field(2.0, ge=0, description="prior weight of the weighted distance")
    time_gating: bool = Field(
        False,
        description="views do not overlap: tracks seen at the same time in two cameras "
        "cannot be the same person",
    )
    time_gate_s: float = Field(
        0.5, ge=0, description="overlap of two tracks' lifetimes tolerated by time gating, s"
    )
    position_gating: bool = Field(
        False,
        description="gallery messages carry ground-plane track states and association is "
        "gated by position (simnet/fusion/positions.py); always on for policy positions",
    )
    position_weight: float = Field(
        0.5, ge=0, description="weight of the position term d²/gate in the association cost"
    )
    position_gate: float = Field(
        CHI2_99_2DOF, gt=0, description="squared Mahalanobis gate of two tracks' positions"
    )
    position_accel: float = Field(
        0.5, gt=0, description="white acceleration of the prediction to a common time, m/s²"
    )
    position_vel_sigma: float = Field(
        0.5, ge=0, description="velocity std assumed by that prediction, m/s"
    )
    overlap_s: float = Field(
        1.0,
        ge=0,
        description="tracks last updated further apart than this are checked by transit "
        "time (received states are up to one batch period old: set it above the period "
        "for live pairs to be gated by position)",
    )
    max_walk_speed: float = Field(
        2.5, gt=0, description="fastest plausible walking speed of the transit check, m/s"
    )
    gallery_source: Literal["tracker", "book"] = Field(
        "tracker",
        description="tracker = the galleries a node sends and associates are its tracker's "
        "own (the RBPF's most likely particle), when the tracker keeps the policy's "
        "representation; book = always accumulate them from the tracker's reported "
        "matches (the fallback for trackers that keep no such gallery, e.g. sort)",
    )
    merge: bool = Field(
        True,
        description="associate with own galleries merged with already matched remote ones "
        "(the paper's merge after association)",
    )

    central: CentralConfig = Field(
        default_factory=CentralConfig, description="fusion centre of the central policy"
    )

    registration: RegistrationConfig = Field(
        default_factory=RegistrationConfig,
        description="relative-bias estimation between platforms for position gating",
    )

    dissemination: DisseminationConfig = Field(
        default_factory=BroadcastDissemination,
        description="broadcast (one hop, default) | store_forward | epidemic: delay-tolerant "
        "bundles kept in a buffer and carried to later contacts",
    )

    @field_validator("dissemination", mode="before")
    @classmethod
    def _dissemination_shorthand(cls, value: object) -> object:
        return dissemination_from(value)

    @property
    def shares_positions(self) -> bool:
        """Gallery messages carry ground states."""
        return self.position_gating or self.policy == "positions"

    @model_validator(mode="after")
    def _edges_increase(self) -> FusionConfig:
        if self.edges is not None:
            if len(self.edges) < 2 or any(b <= a for a, b in itertools.pairwise(self.edges)):
                raise ValueError("edges must be at least 2 strictly increasing values")
        lo, hi = self.s2t_range
        if not lo < hi:
            raise ValueError("s2t_range must be (low, high) with low < high")
        if self.bin_edges == "kmeans" and self.edges is None and self.bins not in KMEANS_EDGES:
            raise ValueError(f"bin_edges kmeans needs bins <= {max(KMEANS_EDGES)}, got {self.bins}")
        return self
