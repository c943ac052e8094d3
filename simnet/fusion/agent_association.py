"""A node's association step: ground states, the position term, sensor registration and
the matching of own tracks with every sender's cached tracks.

Part of :class:`simnet.fusion.agent.FusionAgent` (this class is its base and holds no state
of its own: every attribute used here is set by the agent's constructor).
"""

from __future__ import annotations

from itertools import groupby
from operator import itemgetter
from typing import TYPE_CHECKING

import numpy as np

from simnet.fusion.cache import RemoteView
from simnet.fusion.labels import ID_STRIDE
from simnet.fusion.messages import GalleryMessage
from simnet.fusion.positions import position_cost
from trackers.association import match, time_gate, weighted_bin_distance
from trackers.gallery import cross_distance

if TYPE_CHECKING:
    from simnet.fusion.book import TrackBook
    from simnet.fusion.config import FusionConfig
    from simnet.fusion.labels import GlobalLabels
    from simnet.fusion.positions import PositionParams
    from simnet.fusion.registration import Registration
    from trackers.gallery import GallerySpec


class AgentAssociation:
    """Ground states, position cost, registration and association of a fusion agent."""

    index: int
    cfg: FusionConfig
    spec: GallerySpec
    book: TrackBook
    labels: GlobalLabels
    positions: PositionParams
    registration: Registration | None

    # --- ground states --------------------------------------------------------------------

    def _refresh_ground(self, t: float) -> None:
        """Take the tracker's current ground states (when positions are shared)."""
        if not self.cfg.shares_positions or self.ground_fn is None:
            return
        ids, rows = self.ground_fn()
        for tid, row in zip(ids.tolist(), rows, strict=True):
            self.own_ground[tid] = (t, row)

    def _ground_rows(
        self, table: dict[int, tuple[float, np.ndarray]], ids: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Rows ``(k, 7)`` (NaN where unknown) and their times ``(k,)`` of track ``ids``."""
        rows = np.full((len(ids), 7), np.nan)
        times = np.zeros(len(ids))
        for i, tid in enumerate(ids.tolist()):
            entry = table.get(tid)
            if entry is not None:
                times[i], rows[i] = entry
        return rows, times

    def _store_ground(self, msg: GalleryMessage) -> None:
        if msg.ground is None:
            return
        table = self.remote_ground.setdefault(msg.sender, {})
        for tid, row in zip(msg.local_ids.tolist(), msg.ground, strict=True):
            if np.isfinite(row[0]):
                old = table.get(tid)
                if old is None or old[0] <= msg.created_at:
                    table[tid] = (msg.created_at, row)

    def _pair_rows(
        self, rows: np.ndarray, sender: int, view: RemoteView
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Own ground rows and times of book ``rows``, then the sender's for its tracks."""
        own, own_t = self._ground_rows(self.own_ground, self.book.ids[rows])
        remote, remote_t = self._ground_rows(self.remote_ground.get(sender, {}), view.local_ids)
        return own, own_t, remote, remote_t

    def _position_term(
        self, rows: np.ndarray, sender: int, view: RemoteView, now: float
    ) -> np.ndarray:
        """The position cost ``(own rows, remote tracks)`` against ``sender``'s tracks
        (registered by the sender's estimated offset when registration is on)."""
        own, own_t, remote, remote_t = self._pair_rows(rows, sender, view)
        if self.registration is not None:
            own, remote = self.registration.apply(sender, now, own, remote)
        return position_cost(
            own,
            own_t,
            self.book.last_seen[rows],
            remote,
            remote_t,
            view.last_seen,
            now,
            self.positions,
            evidence_only=self.cfg.policy == "positions",
        )

    def _register(
        self,
        rows: np.ndarray,
        sender: int,
        view: RemoteView,
        now: float,
        matched: tuple[np.ndarray, np.ndarray],
    ) -> None:
        """Feed the sender's offset estimate with pairs (``registration.source``): this
        association's ``matches``; every pair of an own and a sender's track under one
        global label (``labels``); or the pairs near the consensus of all pairs'
        differences (``consensus``, no association needed). Either way both states must
        be known, the own track must have been followed when the sender's was last updated
        (within ``overlap_s``: both cameras saw the person at about the same time), and be
        live now, the sender's live when its message was made (within ``overlap_s``)."""
        assert self.registration is not None
        own, own_t, remote, remote_t = self._pair_rows(rows, sender, view)
        r, c = self._register_candidates(rows, sender, view, matched)
        keep = np.isfinite(own[r, :2]).all(axis=1) & np.isfinite(remote[c, :2]).all(axis=1)
        own_first, own_last = self.book.first_seen[rows][r], self.book.last_seen[rows][r]
        remote_last, gap = view.last_seen[c], self.cfg.overlap_s
        keep &= (own_first <= remote_last + gap) & (own_last >= remote_last - gap)
        keep &= (own_last >= now - gap) & (remote_last >= remote_t[c] - gap)  # live tracks
        r, c = r[keep], c[keep]
        if self.cfg.registration.source == "consensus":
            near = self.registration.consensus_pairs(
                sender, now, (own, own_t), (remote, remote_t), (r, c), self.positions
            )
            r, c = r[near], c[near]
        self.registration.update(
            sender, now, (own[r], own_t[r]), (remote[c], remote_t[c]), self.positions
        )

    def _register_candidates(
        self,
        rows: np.ndarray,
        sender: int,
        view: RemoteView,
        matched: tuple[np.ndarray, np.ndarray],
    ) -> tuple[np.ndarray, np.ndarray]:
        """Candidate pairs ``(own rows, remote rows)`` of the configured source."""
        source = self.cfg.registration.source
        if source == "matches":
            return matched
        if source == "consensus":
            a, b = np.meshgrid(np.arange(len(rows)), np.arange(len(view.local_ids)), indexing="ij")
            return a.ravel(), b.ravel()
        own_gid = self.global_ids(self.book.ids[rows])
        remote_gid = np.array(
            [self.labels.global_id(sender, int(k)) for k in view.local_ids], np.int64
        )
        r, c = np.nonzero(own_gid[:, None] == remote_gid[None, :])
        return r, c

    def registration_summary(self) -> dict[str, dict[str, float | int]]:
        """Per sender index: estimated offset, its std and the pairs used (empty when off)."""
        return {} if self.registration is None else self.registration.summary()

    # --- association ----------------------------------------------------------------------

    def associate(self, frame: int, t: float) -> None:
        """Match own active tracks with every sender heard from since the last batch."""
        senders, self.dirty = sorted(self.dirty), set()
        self._merging = True
        try:
            self._associate(frame, t, senders)
        finally:
            self._merging, self._merge_views = False, None

    def _associate(self, frame: int, t: float, senders: list[int]) -> None:
        rows = self.book.active_rows(frame, self.cfg.max_track_age)
        rows = rows[self.book.n_features(rows) >= self.cfg.min_track_features]
        if len(rows) == 0:
            return
        own_ids = self.book.ids[rows]
        for sender in senders:
            view = self._view(sender, t)
            if view is not None and self.cfg.policy != "positions":
                view = view.subset(view.counts.sum(axis=1) >= self.cfg.min_track_features)
            if view is None or len(view.local_ids) == 0:
                continue
            if self.cfg.policy == "positions":
                dist = np.zeros((len(rows), len(view.local_ids)))
            else:
                bins, counts = self._own_bins(rows, exclude=sender, now=t)
                dist = self._distance(bins, counts, view)
            if self.cfg.shares_positions:
                dist = dist + self._position_term(rows, sender, view, t)
            if self.cfg.time_gating:
                gated = time_gate(
                    self.book.first_seen[rows],
                    self.book.last_seen[rows],
                    view.first_seen,
                    view.last_seen,
                    self.cfg.time_gate_s,
                )
                dist = np.where(gated, np.inf, dist)
            r, c = match(dist, self.cfg.match_threshold, self.cfg.gamma)
            for i, j in zip(r.tolist(), c.tolist(), strict=True):
                own, other = (self.index, int(own_ids[i])), (sender, int(view.local_ids[j]))
                self.labels.add_link(own, other, float(dist[i, j]))  # cost: canonical order
            if self.registration is not None:
                self._register(rows, sender, view, t, (r, c))
            self.stats.associations += 1
            self.stats.matches += len(r)

    def _distance(self, bins: np.ndarray, counts: np.ndarray, view: RemoteView) -> np.ndarray:
        d = min(bins.shape[-1], view.bins.shape[-1])
        if bins.shape[1] != view.bins.shape[1] or d == 0:
            return np.full((len(bins), len(view.bins)), np.inf)
        if self.cfg.bin_distance == "weighted" and self.spec.kind in ("mean", "orientation"):
            return weighted_bin_distance(
                bins[..., :d], counts, view.bins[..., :d], view.counts, self.cfg.bin_prior
            )
        dist = cross_distance(
            bins[..., :d], counts, view.bins[..., :d], view.counts, self.spec.kind
        )
        if self.spec.kind in ("mean", "orientation"):
            dist = dist / np.sqrt(self.spec.slots)  # RMS over bins: one threshold for all L
        return dist

    def _merge_sources(
        self, now: float
    ) -> tuple[dict[int, RemoteView], dict[int, tuple[int, int]]]:
        """Every sender's cached view, and the ``(sender, cache row)`` of each of their
        tracks by its global id. Built once per association step (the caches do not change
        while the node associates), not once per sender associated."""
        if self._merge_views is not None:
            return self._merge_views
        views: dict[int, RemoteView] = {}
        row_of: dict[int, tuple[int, int]] = {}
        for sender in sorted(set(self.remote) | set(self.remote_books)):
            view = self._view(sender, now)
            if view is not None and len(view.local_ids):
                views[sender] = view
                base = sender * ID_STRIDE
                for j, track in enumerate(view.local_ids.tolist()):
                    row_of[base + track] = (sender, j)
        if self._merging:
            self._merge_views = (views, row_of)
        return views, row_of

    def _own_bins(
        self, rows: np.ndarray, exclude: int, now: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Own galleries, merged with the matched galleries of other senders (the paper's merge)."""
        bins, counts = self.book.bins(rows)
        if not self.cfg.merge or self.spec.kind not in ("mean", "orientation"):
            return bins, counts
        views, row_of = self._merge_sources(now)
        if not any(sender != exclude for sender in views):
            return bins, counts
        bins, counts = bins.astype(np.float64), counts.astype(np.float64)
        for i, tid in enumerate(self.book.ids[rows].tolist()):
            # the received galleries labelled like this track, by sender then cache row
            extra = [
                hit
                for g in self.labels.member_ids(self.index, tid)
                if (hit := row_of.get(g)) is not None and hit[0] != exclude
            ]
            if not extra:
                continue
            extra.sort()
            parts, n = [(bins[i] * counts[i][:, None])[None]], counts[i].copy()
            for sender, group in groupby(extra, key=itemgetter(0)):
                view, js = views[sender], [j for _, j in group]
                if view.bins.shape[1:] == bins.shape[1:]:
                    c = view.counts[js]
                    parts.append(view.bins[js] * c[:, :, None])
                    n += c.sum(0)  # whole counts: exact in any order
            # the weighted galleries added one after the other, in this order: a
            # cumulative sum's last row is that sequence of additions, in one call
            total = np.cumsum(np.concatenate(parts), axis=0)[-1] if len(parts) > 1 else parts[0][0]
            bins[i] = total / np.maximum(n, 1)[:, None]
            counts[i] = n
        return bins.astype(np.float32), counts.astype(np.int64)
