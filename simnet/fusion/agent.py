"""A node's fusion protocol: build galleries, send them, cache what arrives, associate.

Sharing policies share one code path; they differ only in the representation of a
track (:func:`representation`) and in when messages go out:

- gallery policies (``full``, ``mean``, ``random``, ``orientation``): every
  ``period_frames`` frames a node broadcasts a :class:`GalleryMessage` of its active
  tracks, then associates its tracks with every gallery received since the last batch;
- ``detections``: every frame a node sends every detection's feature and S2T ratio
  (:class:`DetectionMessage`) to all neighbours; receivers build orientation galleries
  keyed by the sender's track ids and associate them like received galleries every
  ``period_frames`` frames (not centralized: no node tracks over all cameras);
- ``central`` (the centralized reference): every frame a node sends its detections
  (:class:`ObservationMessage`) to the fusion centre node, which runs one multi-camera
  tracker over all of them (:mod:`simnet.fusion.central`); nodes do not associate;
- ``positions``: gallery messages without features, carrying each track's ground-plane
  state (:mod:`simnet.fusion.positions`), in the compact wire layout (version 4, no boxes;
  label-only messages too); association by position alone;
- ``none``: nothing is sent.

With ``position_gating`` (always for ``positions``), gallery messages carry ground states
and the association cost adds the position term of :mod:`simnet.fusion.positions`; with
``fusion.registration.enabled`` each receiver also estimates every sender's ground-frame
offset from confidently matched pairs and gates the sender's positions shifted by it
(:mod:`simnet.fusion.registration`).

Every message also carries the sender's label evidence (aliases), so labels converge
over multi-hop networks; see :mod:`simnet.fusion.labels`. The association step (ground
states, position term, registration, matching) is in :mod:`simnet.fusion.agent_association`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from simnet.fusion.agent_association import AgentAssociation
from simnet.fusion.book import TrackBook
from simnet.fusion.cache import GalleryCache, RemoteView
from simnet.fusion.central import FusionCentre
from simnet.fusion.config import FusionConfig
from simnet.fusion.dissemination import make_disseminator
from simnet.fusion.labels import GlobalLabels, global_to_key
from simnet.fusion.messages import (
    ALIAS_DTYPE,
    DetectionMessage,
    GalleryMessage,
    MessageFormatError,
    ObservationMessage,
    decode_message,
    dense_gallery,
    restamp,
)
from simnet.fusion.positions import PositionParams
from simnet.fusion.registration import BiasModel, Registration, RegistrationParams
from simnet.network.base import Delivery, Network
from simnet.network.csma import SharedMediumNetwork
from trackers.gallery import GallerySpec
from trackers.orientation import binning_edges, s2t_ratio
from trackers.types import Detections, GallerySnapshot, TrackFrame

MAX_ALIASES = 8  # label evidence sent per track

#: Own ground states on demand: track ids ``(k,)`` and wire rows ``(k, 7)``
#: (:func:`simnet.fusion.positions.pack_states`) at the current time.
GroundFn = Callable[[], tuple[np.ndarray, np.ndarray]]
#: The tracker's own galleries on demand (:meth:`trackers.base.Tracker.gallery`), with the
#: node's track ids.
GalleryFn = Callable[[], GallerySnapshot]
#: Ground positions ``(n, 2)`` and covariances ``(n, 2, 2)`` of a frame's detections
#: (:func:`simnet.fusion.central.detections_on_ground`), for the ``central`` policy.
DetectionGroundFn = Callable[[Detections], tuple[np.ndarray, np.ndarray]]


def representation(cfg: FusionConfig) -> GallerySpec:
    """The gallery a policy shares (``detections`` receivers build orientation galleries)."""
    kind = "orientation" if cfg.policy in ("detections", "none", "central") else cfg.policy
    kind = "mean" if kind == "positions" else kind  # kept for lifetimes, never sent
    edges = tuple(cfg.edges) if cfg.edges is not None else None
    if edges is None and cfg.bin_edges == "kmeans":
        edges = tuple(binning_edges("kmeans", cfg.bins).tolist())
    return GallerySpec(kind, cfg.bins, edges, tuple(cfg.s2t_range), cfg.full_budget)


def tracker_gallery_fits(tracker: GallerySpec | None, shared: GallerySpec) -> bool:
    """Whether a tracker's own galleries give the representation a policy shares.

    ``mean`` comes from any tracker gallery (each keeps the overall running mean); other
    kinds need the same kind and slots, and ``orientation`` the same S2T edges.
    """
    if tracker is None:
        return False
    if shared.kind == "mean":
        return True
    if tracker.kind != shared.kind or tracker.slots != shared.slots:
        return False
    if shared.kind == "orientation":
        return bool(np.array_equal(tracker.bin_edges(), shared.bin_edges()))
    return True


@dataclass
class FusionStats:
    """Counters for the run summary."""

    sent: int = 0
    received: int = 0
    bad: int = 0
    associations: int = 0
    matches: int = 0


class FusionAgent(AgentAssociation):
    """Fusion state and protocol of one node.

    Parameters
    ----------
    index : int
        The node's position in the scenario's sensor list (first half of its keys).
    node_id : str
    cfg : FusionConfig
    network : Network
    rng : numpy.random.Generator
        Bin draws of ``random`` galleries.
    """

    def __init__(
        self,
        index: int,
        node_id: str,
        cfg: FusionConfig,
        network: Network,
        rng: np.random.Generator,
    ) -> None:
        self.index = index
        self.node_id = node_id
        self.cfg = cfg
        self.network = network
        self.rng = rng
        self.spec = representation(cfg)
        self.labels = GlobalLabels()
        #: per sender, the label evidence (bytes) of the last gallery applied
        self._applied: dict[int, tuple[bytes, ...]] = {}
        self.stats = FusionStats()
        #: while associating: every sender's view and (sender, row) by global id
        self._merging = False
        self._merge_views: tuple[dict[int, RemoteView], dict[int, tuple[int, int]]] | None = None
        self.ground_fn: GroundFn | None = None
        #: Frames after its last match within which the tracker may match a track again
        #: (None: unknown, and the book is never trimmed); set by the node.
        self.hold_frames: int | None = None
        self.gallery_fn: GalleryFn | None = None
        self.positions = PositionParams(
            cfg.position_gate,
            cfg.position_weight,
            cfg.position_accel,
            cfg.position_vel_sigma,
            cfg.overlap_s,
            cfg.max_walk_speed,
        )
        self.bias_models: dict[int, BiasModel] = {}
        self.out = make_disseminator(cfg.dissemination, index, node_id, network)
        self.jitter = cfg.batch_jitter
        if self.jitter == "auto":
            self.jitter = "random" if isinstance(network, SharedMediumNetwork) else "none"
        self._window = 0  # the period (window of T frames) whose batch is due next
        self._offset = self._draw_offset()
        self.det_ground_fn: DetectionGroundFn | None = None
        self.centre_id = node_id
        self.centre: FusionCentre | None = None
        if cfg.policy == "central":
            self.centre_id = cfg.central.node or network.nodes[0]
            if node_id == self.centre_id:
                centre = self.centre = FusionCentre(len(network.nodes), cfg)
                network.summary_hooks.append(("central", lambda: dict(vars(centre.stats))))
        self._reset_state()

    def _reset_state(self) -> None:
        self.book = TrackBook(self.spec, self.rng)
        self.remote: dict[int, GalleryCache] = {}
        self.remote_books: dict[int, TrackBook] = {}
        self.dirty: set[int] = set()
        self.batch = 0
        self.last_send_frame = 0
        self.sent_labels: dict[int, tuple[int, ...]] = {}  # track -> label evidence last sent
        # (book version, rows, global ids, aliases) of the last gallery of book galleries
        # sent, and its bytes
        self._last_gallery: tuple[tuple[int, bytes, bytes, bytes], bytes] | None = None
        self.own_ground: dict[int, tuple[float, np.ndarray]] = {}  # track -> (time, row)
        self.remote_ground: dict[int, dict[int, tuple[float, np.ndarray]]] = {}
        self.registration = self._new_registration()

    def _new_registration(self) -> Registration | None:
        """The offset estimator (None unless ``fusion.registration.enabled`` with positions)."""
        reg = self.cfg.registration
        if not (reg.enabled and self.cfg.shares_positions):
            return None
        models = {
            i: BiasModel(
                m.sigma if reg.bias_sigma is None else reg.bias_sigma,
                m.tau if reg.bias_tau is None else reg.bias_tau,
            )
            for i, m in self.bias_models.items()
        }
        default = None  # platforms not described (a bare agent): the configured values
        if reg.bias_sigma is not None:
            default = BiasModel(reg.bias_sigma, 60.0 if reg.bias_tau is None else reg.bias_tau)
        peers = {i: m for i, m in models.items() if i != self.index}
        names = ("gate", "min_pairs", "adapt", "scale_min", "memory", "bandwidth", "window_s")
        params = RegistrationParams(
            **{k: getattr(reg, k) for k in names}, max_offset=reg.max_offset
        )
        return Registration(params, models.get(self.index, default), peers, default)

    def set_bias_models(self, models: dict[int, BiasModel]) -> None:
        """The configured horizontal GNSS bias of every platform, by node index (their
        nominal error model, as a data sheet gives it), for registration."""
        self.bias_models = dict(models)
        self.registration = self._new_registration()

    def reset(self) -> None:
        """Forget tracks and caches (node restart); labels already learnt stay valid."""
        self._reset_state()
        self.out.reset()
        if self.centre is not None:
            self.centre.restart()

    def finish(self) -> None:
        """End of the run: the fusion centre tracks whatever has arrived."""
        if self.centre is not None:
            self.centre.finish()

    # --- batch timing (fusion.batch_jitter) ------------------------------------------------

    def _draw_offset(self) -> int:
        """Frame offset of the next batch within its period (0 without jitter)."""
        if self.jitter == "none":
            return 0
        return int(self.rng.integers(0, self.cfg.period_frames))

    def batch_due(self, frame: int) -> bool:
        """Whether the node runs a batch (:meth:`tick`) at ``frame``.

        Frames are grouped in periods ``[wT, (w+1)T)``; each period's batch runs at frame
        ``wT + offset`` (``none``: offset 0, i.e. ``frame % T == 0`` as always; ``phase``: one
        offset per node; ``random``: a new offset per period). A period whose batch frame was
        missed (node down) is skipped.
        """
        T = self.cfg.period_frames
        if self.jitter == "none":
            return frame % T == 0
        window = frame // T
        if window > self._window:  # a period passed without its batch
            self._window = window
        if window < self._window or frame != window * T + self._offset:
            return False
        self._window = window + 1
        if self.jitter == "random":
            self._offset = self._draw_offset()
        return True

    # --- own tracks -----------------------------------------------------------------------

    def use_tracker_galleries(self, spec: GallerySpec | None, fn: GalleryFn) -> bool:
        """Take own galleries from the tracker (``gallery_source: tracker``) when its
        representation ``spec`` gives the policy's; returns whether it does.

        Then the galleries sent and associated are the tracker's own (for the RBPF, those
        of its most likely particle), refreshed every frame; the book keeps lifetimes and
        boxes, and a track the tracker has dropped keeps the gallery it last had there.
        Otherwise the book accumulates the features of the tracker's reported matches.
        """
        uses = (
            self.cfg.gallery_source == "tracker"
            and self.cfg.policy not in ("none", "positions", "central")
            and tracker_gallery_fits(spec, self.spec)
        )
        self.gallery_fn = fn if uses else None
        return uses

    def _take_tracker_galleries(self) -> None:
        """Copy the tracker's current galleries into the book."""
        assert self.gallery_fn is not None
        snap = self.gallery_fn()
        if len(snap) == 0 or snap.bins.shape[-1] == 0:
            return
        if snap.mean is None or snap.n_mean is None:  # a tracker that keeps no overall mean
            n_mean = snap.counts.sum(axis=1)
            total = (snap.bins * snap.counts[..., None]).sum(axis=1)
            mean = total / np.maximum(n_mean, 1)[:, None]
        else:
            mean, n_mean = snap.mean, snap.n_mean
        if self.spec.kind == "mean" and snap.kind != "mean":
            bins, counts = mean[:, None, :], n_mean[:, None]
        else:
            bins, counts = snap.bins, snap.counts
        self.book.set_galleries(snap.track_ids, bins, counts, mean, n_mean)

    def observe(self, frame: int, t: float, out: TrackFrame, dets: Detections) -> None:
        """Fold this frame's matched detections into the book (or take the tracker's
        galleries); send detections under the ``central`` policy."""
        if self.centre is not None:
            self.centre.advance(t)
        if dets.features is None or len(dets) == 0:
            return
        if self.cfg.policy == "central":
            self._send_observations(frame, t, out, dets)
            return
        s2t = _s2t(dets)
        matched = out.det_index >= 0
        di = out.det_index[matched]
        ids = out.track_ids[matched]
        own = self.gallery_fn is not None
        self.book.add(frame, t, ids, out.boxes[matched], dets.features[di], s2t[di], fold=not own)
        if own:
            self._take_tracker_galleries()
        for tid in ids.tolist():
            self.labels.note_lifetime((self.index, tid), t, t)
        if self.cfg.policy == "detections":
            track_of = np.full(len(dets), -1, np.int64)
            track_of[di] = out.track_ids[matched]
            self._send_detections(frame, t, dets, track_of, s2t)

    def global_ids(self, track_ids: np.ndarray) -> np.ndarray:
        """Current global ids ``(k,)`` of local tracks."""
        gid, me = self.labels.global_id, self.index
        return np.array([gid(me, k) for k in track_ids.tolist()], np.int64)

    def tick(self, frame: int, t: float) -> None:
        """Once per batch: associate with what has arrived, then share own galleries."""
        if self.cfg.policy in ("none", "central"):
            self._trim(frame, t)
            return
        if self.gallery_fn is not None:
            self._take_tracker_galleries()
        self._refresh_ground(t)
        self.associate(frame, t)
        self.batch += 1
        sent = np.zeros(0, np.int64)
        if self.cfg.policy != "detections":
            sent = self._send_galleries(frame, t)
        self._send_labels(t, exclude=sent)
        self.last_send_frame = frame
        self._trim(frame, t)

    def _trim(self, frame: int, t: float) -> None:
        """Drop own tracks no later batch can select (:meth:`TrackBook.trim`): unseen for
        ``cache_ttl_s`` and for more than ``max_track_age`` frames and than the tracker
        may keep them (:attr:`hold_frames`); with them their sent label evidence and
        ground states, which are only read for selected tracks. (Received detection
        tracks of the ``detections`` policy are kept: when a sender matches its track
        again is not known here.)"""
        if self.hold_frames is None:
            return
        cfg = self.cfg
        age = max(cfg.max_track_age, self.hold_frames)
        for tid in self.book.trim(t, cfg.cache_ttl_s, frame, age).tolist():
            self.sent_labels.pop(tid, None)
            self.own_ground.pop(tid, None)

    # --- sending --------------------------------------------------------------------------

    def _label_sets(self, track_ids: np.ndarray) -> list[list[tuple[int, int]]]:
        """The label set (sorted keys) of each own track of ``track_ids``."""
        members, me = self.labels.members, self.index
        return [members((me, tid)) for tid in track_ids.tolist()]

    def _aliases(
        self, track_ids: np.ndarray, sets: list[list[tuple[int, int]]] | None = None
    ) -> np.ndarray:
        """Label evidence of ``track_ids`` as alias rows (``sets``: their
        :meth:`_label_sets`, if already known)."""
        if sets is None:
            sets = self._label_sets(track_ids)
        out = []
        for row, (tid, keys) in enumerate(zip(track_ids.tolist(), sets, strict=True)):
            if len(keys) == 1 and keys[0] == (self.index, tid):
                continue  # a track alone in its set has no aliases
            me = (self.index, tid)
            others = [k for k in keys if k != me][:MAX_ALIASES]
            out += [(row, node, track) for node, track in others]
        return np.array(out, ALIAS_DTYPE) if out else np.zeros(0, ALIAS_DTYPE)

    def _selected_rows(self, frame: int, t: float) -> np.ndarray:
        cfg = self.cfg
        if cfg.refresh_every and self.batch % cfg.refresh_every == 0:
            n = len(self.book)
            rows = np.flatnonzero(self.book.last_seen[:n] >= t - cfg.cache_ttl_s)
            return rows[self.book.n_features(rows) >= cfg.min_track_features]
        rows = self.book.active_rows(frame, cfg.max_track_age)
        rows = rows[self.book.n_features(rows) >= cfg.min_track_features]
        if cfg.updated_only:
            rows = rows[self.book.last_frame[rows] > self.last_send_frame]
        if self.cfg.top_k is not None and len(rows) > self.cfg.top_k:
            order = np.argsort(-self.book.last_frame[rows], kind="stable")[: self.cfg.top_k]
            rows = np.sort(rows[order])
        return rows

    def _broadcast_tracks(
        self,
        rows: np.ndarray,
        t: float,
        kind: str,
        bins: np.ndarray | None = None,
        counts: np.ndarray | None = None,
    ) -> np.ndarray:
        """One gallery message (or, with L = D = 0, a label-only one) for book ``rows``;
        ``bins`` and ``counts`` None: the book's galleries of those rows."""
        ids = self.book.ids[rows]
        sets = self._label_sets(ids)  # the labels do not change while the message is built
        ground = None
        if kind == "gallery" and self.cfg.shares_positions:
            ground = self._ground_rows(self.own_ground, ids)[0]
        global_ids, aliases = self.global_ids(ids), self._aliases(ids, sets)
        key = None
        if bins is None and ground is None:  # a message of book galleries alone
            key = (self.book.version, rows.tobytes(), global_ids.tobytes(), aliases.tobytes())
        if key is not None and self._last_gallery is not None and self._last_gallery[0] == key:
            payload = restamp(self._last_gallery[1], self.batch, t)
        else:
            if bins is None:
                bins, counts = self.book.bins(rows)
                bins = bins[..., : self.cfg.feature_dim]
            msg = GalleryMessage(
                sender=self.index,
                batch=self.batch,
                created_at=t,
                local_ids=ids,
                global_ids=global_ids,
                first_seen=self.book.first_seen[rows],
                last_seen=self.book.last_seen[rows],
                boxes=self.book.boxes[rows],
                counts=counts,
                bins=bins,
                aliases=aliases,
                precision=self.cfg.precision,
                sparse=kind == "gallery" and self.spec.kind == "full",
                ground=ground,
                compact=self.cfg.policy == "positions",  # the cheapest message: version 4
            )
            payload = msg.encode()
        if key is not None:
            self._last_gallery = (key, payload)
        self.out.send(payload, kind)
        self.stats.sent += 1
        for tid, keys in zip(ids.tolist(), sets, strict=True):
            self.sent_labels[tid] = _evidence(keys)
        return ids

    def _send_galleries(self, frame: int, t: float) -> np.ndarray:
        """Broadcast the galleries of the selected tracks; returns their ids.

        A node that has seen nothing new since its last batch (the same book, rows and
        label evidence) sends its last gallery message again with the new batch number
        and time (:func:`~simnet.fusion.messages.restamp`): the same bytes as encoding it
        afresh.
        """
        rows = self._selected_rows(frame, t)
        if len(rows) == 0:
            return np.zeros(0, np.int64)
        if self.cfg.policy == "positions":
            k = len(rows)
            bins, counts = np.zeros((k, 0, 0), np.float32), np.zeros((k, 0), np.int64)
            return self._broadcast_tracks(rows, t, "gallery", bins, counts)
        return self._broadcast_tracks(rows, t, "gallery")

    def _label_evidence(self, track: int) -> tuple[int, ...]:
        return _evidence(self.labels.members((self.index, track)))

    def _send_labels(self, t: float, exclude: np.ndarray) -> None:
        """Label evidence of tracks whose label set changed since it was last sent.

        Galleries (or detections) only go out for tracks alive now, but a match found
        later can still unite an ended track; this small control message (no features)
        carries such changes to every node so labels converge.
        """
        n = len(self.book)
        rows = np.flatnonzero(self.book.last_seen[:n] >= t - self.cfg.cache_ttl_s)
        skip = set(exclude.tolist())
        ids = sorted(set(self.book.ids[rows].tolist()) - skip)  # as np.setdiff1d: sorted
        changed = [
            tid
            for tid in ids
            if self._label_evidence(tid) != self.sent_labels.get(tid, (self.index, tid))
        ]
        if not changed:
            return
        rows = np.array([self.book.rows[tid] for tid in changed], np.int64)
        k = len(rows)
        empty_bins = np.zeros((k, 0, 0), np.float32)
        self._broadcast_tracks(rows, t, "control", empty_bins, np.zeros((k, 0), np.int64))

    def _send_detections(
        self, frame: int, t: float, dets: Detections, track_of: np.ndarray, s2t: np.ndarray
    ) -> None:
        if len(dets) == 0:
            return
        assert dets.features is not None
        msg = DetectionMessage(
            sender=self.index,
            frame=frame,
            time=t,
            track_ids=track_of,
            boxes=dets.boxes.astype(np.float32),
            scores=dets.scores.astype(np.float32),
            s2t=s2t.astype(np.float32),
            features=dets.features[:, : self.cfg.feature_dim],
            aliases=self._aliases(track_of),
            precision=self.cfg.precision,
        )
        self.out.send(msg.encode(), "detections")
        self.stats.sent += 1

    def _send_observations(self, frame: int, t: float, out: TrackFrame, dets: Detections) -> None:
        """This frame's detections to the fusion centre (its own go to it directly)."""
        assert dets.features is not None
        track_of = np.full(len(dets), -1, np.int64)
        matched = out.det_index >= 0
        track_of[out.det_index[matched]] = out.track_ids[matched]
        xy = cov = None
        if self.det_ground_fn is not None:
            xy, cov = self.det_ground_fn(dets)
        msg = ObservationMessage(
            sender=self.index,
            frame=frame,
            time=t,
            track_ids=track_of,
            boxes=dets.boxes.astype(np.float32),
            scores=dets.scores.astype(np.float32),
            features=dets.features[:, : self.cfg.feature_dim],
            keypoints=dets.keypoints,
            ground_xy=xy,
            ground_cov=cov,
            precision=self.cfg.precision,
        )
        payload = msg.encode()
        if self.centre is not None:  # the same quantization as what the others send
            self.centre.add(ObservationMessage.decode(payload))
            return
        self.network.send(self.node_id, payload, "detections", dst=self.centre_id)
        self.stats.sent += 1

    # --- receiving ------------------------------------------------------------------------

    def receive(self, delivery: Delivery) -> None:
        """Cache a delivered message and apply the label evidence it carries.

        Labels, lifetimes and aliases are applied on arrival (they change the node's
        global ids at once); gallery features stay encoded in the cache until an
        association needs them (:class:`~simnet.fusion.cache.GalleryCache`).
        """
        unwrapped = self.out.receive(delivery)  # delay-tolerant bundles are unwrapped here
        if unwrapped is None:
            return
        delivery = unwrapped
        if self._renew_gallery(delivery.payload):
            return
        try:
            msg = decode_message(delivery.payload, lazy=True)
        except MessageFormatError:
            self.stats.bad += 1
            return
        if msg.sender == self.index:
            return
        self.stats.received += 1
        if isinstance(msg, ObservationMessage):
            if self.centre is not None:
                self.centre.add(msg)
                self.centre.advance(delivery.delivered_at)
            return
        ids = msg.local_ids if isinstance(msg, GalleryMessage) else msg.track_ids
        self._apply_aliases(msg.sender, ids, msg.aliases)
        if isinstance(msg, GalleryMessage):
            self._store_gallery(msg)
        else:
            self._store_detections(msg)
        self.dirty.add(msg.sender)

    def _renew_gallery(self, data: bytes) -> bool:
        """Receive a gallery message whose wire records (tracks, labels, lifetimes, boxes,
        counts, aliases) repeat those of the sender's last cached batch — a sender that
        has seen nothing new — from its header alone: its features replace the pending
        ones. Applying its labels and aliases again would change nothing (the evidence is
        already held), nor would rewriting the cache's rows. False for any other message
        (decode it then).
        """
        head = dense_gallery(data)
        if head is None:
            return False
        sender, batch, block = head
        cache = self.remote.get(sender)
        if cache is None or sender == self.index or cache.renew(batch, block) is None:
            return False
        self.stats.received += 1  # a stale batch too, as when decoded
        self.dirty.add(sender)
        return True

    def _apply_aliases(self, sender: int, ids: np.ndarray, aliases: np.ndarray) -> None:
        for row, node, track in aliases.tolist():
            if row < len(ids) and ids[row] >= 0:
                self.labels.add_link((sender, int(ids[row])), (int(node), int(track)))

    def _store_gallery(self, msg: GalleryMessage) -> None:
        self._store_ground(msg)
        if msg.bins.shape[1] == 0 and msg.ground is None:  # a label-only control message
            self._apply_labels(msg)
            return
        cache = self.remote.get(msg.sender)
        if cache is None:
            cache = self.remote[msg.sender] = GalleryCache(self.cfg.cache_ttl_s)
        bins = msg.bins if msg.features is None else msg.features
        if not cache.update(
            msg.batch, msg.local_ids, msg.first_seen, msg.last_seen, bins, msg.counts
        ):
            return  # a stale or duplicate batch
        self._apply_labels(msg)

    def _apply_labels(self, msg: GalleryMessage) -> None:
        """Lifetimes and current labels of the sender's tracks.

        Evidence only grows (lifetimes widen, link costs only fall), and applying what the
        labels already hold changes nothing; so a message whose tracks, labels and
        lifetimes are byte for byte those of the last one applied from its sender (a
        sender repeating old tracks) is not applied again.
        """
        evidence = (
            msg.local_ids.tobytes(),
            msg.global_ids.tobytes(),
            msg.first_seen.tobytes(),
            msg.last_seen.tobytes(),
        )
        if self._applied.get(msg.sender) == evidence:
            return
        self._applied[msg.sender] = evidence
        for local, gid, first, last in zip(
            msg.local_ids.tolist(),
            msg.global_ids.tolist(),
            msg.first_seen.tolist(),
            msg.last_seen.tolist(),
            strict=True,
        ):
            self.labels.note_lifetime((msg.sender, local), first, last)
            self.labels.add_link((msg.sender, local), global_to_key(gid))

    def _store_detections(self, msg: DetectionMessage) -> None:
        book = self.remote_books.get(msg.sender)
        if book is None:
            book = self.remote_books[msg.sender] = TrackBook(self.spec, self.rng)
        keep = msg.track_ids >= 0
        for tid in msg.track_ids[keep].tolist():
            self.labels.note_lifetime((msg.sender, tid), msg.time, msg.time)
        book.add(
            msg.frame,
            msg.time,
            msg.track_ids[keep],
            msg.boxes[keep],
            msg.features[keep],
            msg.s2t[keep].astype(np.float64),
        )

    def _view(self, sender: int, t: float) -> RemoteView | None:
        if sender in self.remote:
            return self.remote[sender].view(t)
        book = self.remote_books.get(sender)
        if book is None or len(book) == 0:
            return None
        n = len(book)
        rows = np.flatnonzero(book.last_seen[:n] >= t - self.cfg.cache_ttl_s)
        bins, counts = book.bins(rows)
        return RemoteView(book.ids[rows], book.first_seen[rows], book.last_seen[rows], bins, counts)


def _evidence(keys: list[tuple[int, int]]) -> tuple[int, ...]:
    """A label set's keys flattened ``(node, track, node, track, ...)``."""
    if len(keys) == 1:
        return tuple(keys[0])
    return tuple(k for key in keys for k in key)


def _s2t(dets: Detections) -> np.ndarray:
    if dets.keypoints is None:
        return np.full(len(dets), np.nan)
    return s2t_ratio(dets.keypoints)
