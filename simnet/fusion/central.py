"""The fusion centre of the ``central`` policy: one multi-camera tracker over every detection.

Every node sends each frame's detections (boxes, scores, features, keypoints, and ground
positions when it tracks on the ground plane) to the centre node as an
:class:`~simnet.fusion.messages.ObservationMessage` over the network; the centre's own
detections go to it directly. The centre keeps a *reorder buffer*: a frame taken at time
``t`` is tracked at ``t + lag_s`` (or when the centre next hears from the network after
that), all buffered frames in the order ``(time, camera, frame)``. A frame that arrives
after a later frame has already been tracked is *late* and is dropped, as are frames lost on
the way: both cost the centre exactly what they would cost a real one. With every frame
arriving within ``lag_s`` the centre's labels are those of one
:class:`~trackers.multicam.MultiCameraTracker` over the merged detections of all cameras.

Labels: the centre's identity ``i`` is the global id ``key_to_global((n_nodes, i))`` (the
centre numbers its identities as a virtual node after the last sensor). After the run the
rows of the ``tracks`` table (each node's local tracker output, so every policy is scored
on the same rows) are relabelled (:meth:`FusionCentre.relabel`): a row takes the centre's
label of the detection its track was assigned in that frame: ``global_id`` the identity
the centre gave it when it tracked it (``lag_s`` or more after the frame), and
``final_global_id`` its identity at the end of the run (tracklets linked later change it).
A row whose detection the centre never tracked (lost, late) takes, online, the label the
centre gave the same local track most recently before, and, finally, the final label most
often given to that local track; with none it keeps its own unshared key ``(node, track)``,
a label of its own. The node's track ids serve only this bookkeeping: the centre never
uses them to associate.
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from simnet.fusion.config import FusionConfig
from simnet.fusion.labels import key_to_global
from simnet.fusion.messages import ObservationMessage
from simnet.ground_view import pose_covariance
from trackers.gallery import GallerySpec
from trackers.ground_projection import back_project
from trackers.ground_sort import GroundTracker
from trackers.multicam import CameraFrame, MultiCameraParams, MultiCameraTracker
from trackers.types import Detections


def centre_params(cfg: FusionConfig) -> MultiCameraParams:
    """The multi-camera tracker's parameters from the scenario's ``fusion`` section."""
    c = cfg.central
    return MultiCameraParams(
        max_distance=c.max_distance,
        app_weight=c.app_weight,
        min_iou=c.min_iou,
        max_gap_s=c.max_gap_s,
        max_coast_s=c.max_coast_s,
        min_hits=cfg.min_track_features,
        match_threshold=cfg.match_threshold,
        gamma=cfg.gamma,
        bin_distance=cfg.bin_distance,
        bin_prior=cfg.bin_prior,
        time_gating=cfg.time_gating,
        time_gate_s=cfg.time_gate_s,
        gate=cfg.position_gate if c.gate is None else c.gate,
        accel=cfg.position_accel,
        max_speed=cfg.max_walk_speed,
    )


def centre_spec(cfg: FusionConfig) -> GallerySpec:
    """The identities' orientation gallery (the scenario's shared bin edges)."""
    edges = tuple(cfg.edges) if cfg.edges is not None else None
    return GallerySpec("orientation", cfg.bins, edges, tuple(cfg.s2t_range), cfg.full_budget)


@dataclass
class CentreStats:
    """Counters for the run summary (``metrics.json["network"]["central"]``)."""

    frames_received: int = 0
    frames_tracked: int = 0
    frames_late: int = 0
    frames_lost_on_restart: int = 0
    detections_tracked: int = 0
    identities: int = 0


@dataclass(order=True)
class _Pending:
    key: tuple[float, int, int]
    msg: ObservationMessage = field(compare=False)


class FusionCentre:
    """Reorder buffer, multi-camera tracker and label record of the centre node.

    Parameters
    ----------
    n_nodes : int
        Sensors in the scenario (the centre's virtual node index).
    cfg : FusionConfig
    """

    def __init__(self, n_nodes: int, cfg: FusionConfig) -> None:
        self.n_nodes = n_nodes
        self.lag = cfg.central.lag_s
        self.spec = centre_spec(cfg)
        self.params = centre_params(cfg)
        self.tracker: MultiCameraTracker | None = None  # made at the first feature
        self.stats = CentreStats()
        self._pending: list[_Pending] = []
        self._done: tuple[float, int, int] = (-np.inf, -1, -1)
        self._rows: list[tuple[np.ndarray, ...]] = []

    def add(self, msg: ObservationMessage) -> None:
        """Buffer a node's frame (a late one is counted and dropped)."""
        self.stats.frames_received += 1
        key = (float(msg.time), int(msg.sender), int(msg.frame))
        if key <= self._done:
            self.stats.frames_late += 1
            return
        heapq.heappush(self._pending, _Pending(key, msg))

    def advance(self, now: float) -> None:
        """Track every buffered frame taken at or before ``now - lag_s``, in order."""
        until = now - self.lag
        while self._pending and self._pending[0].key[0] <= until:
            self._track(heapq.heappop(self._pending))

    def finish(self) -> None:
        """End of the run: track everything that has arrived."""
        while self._pending:
            self._track(heapq.heappop(self._pending))

    def restart(self) -> None:
        """The centre node crashed: its buffer is lost (its identities survive)."""
        self.stats.frames_lost_on_restart += len(self._pending)
        self._pending = []

    def _track(self, item: _Pending) -> None:
        msg = item.msg
        self._done = item.key
        self.stats.frames_tracked += 1
        if len(msg) == 0:
            return
        if self.tracker is None:
            dim = msg.features.shape[1]
            self.tracker = MultiCameraTracker(self.n_nodes, self.spec, self.params, dim)
        dets = Detections(msg.boxes, msg.scores, msg.features, msg.keypoints)
        frame = CameraFrame(msg.sender, msg.time, dets, msg.ground_xy, msg.ground_cov)
        tracklets, ident = self.tracker.step(frame)
        self.stats.detections_tracked += len(ident)
        self.stats.identities = self.tracker.n_identities
        keep = msg.track_ids >= 0
        n = int(keep.sum())
        if n:
            self._rows.append(
                (
                    np.full(n, msg.sender, np.int64),
                    np.full(n, msg.frame, np.int64),
                    msg.track_ids[keep],
                    tracklets[keep],
                    ident[keep],
                )
            )

    # --- labels of the tracks table --------------------------------------------------------

    def label_table(self) -> pd.DataFrame:
        """The centre's labels of every tracked detection that a node's track had been
        assigned: ``node, frame, track`` (the node's row), ``online`` (the global label
        the centre gave it when it tracked it) and ``final`` (the label of its tracklet at
        the end, after later links)."""
        cols = ["node", "frame", "track", "tracklet", "online"]
        if not self._rows or self.tracker is None:
            empty = {c: np.zeros(0, np.int64) for c in [*cols[:3], "online", "final"]}
            return pd.DataFrame(empty)
        parts = [np.concatenate([r[k] for r in self._rows]) for k in range(5)]
        table = pd.DataFrame(dict(zip(cols, parts, strict=True)))
        base = key_to_global((self.n_nodes, 0))
        uniq, inv = np.unique(table["tracklet"].to_numpy(), return_inverse=True)
        table["final"] = base + self.tracker.identity_of(uniq)[inv]
        table["online"] = base + table["online"]
        table = table.drop(columns="tracklet")
        return table.drop_duplicates(["node", "frame", "track"], keep="first")

    def relabel(
        self, nodes: np.ndarray, frames: np.ndarray, tracks: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Online and final global ids ``(m,)`` of ``tracks``-table rows (module docstring).

        Parameters
        ----------
        nodes, frames, tracks : ndarray, shape (m,), int64
            Node index, frame and local track id of each row.
        """
        stride = key_to_global((1, 0))
        own = nodes.astype(np.int64) * stride + tracks.astype(np.int64)
        online, final = own.copy(), own.copy()
        table = self.label_table()
        if table.empty or len(nodes) == 0:
            return online, final
        table = table.sort_values(["node", "track", "frame"], kind="stable")
        t_key = table["node"].to_numpy() * stride + table["track"].to_numpy()
        t_frame = table["frame"].to_numpy()
        t_online, t_final = table["online"].to_numpy(), table["final"].to_numpy()
        majority = _majority(table)
        starts = np.flatnonzero(np.r_[True, t_key[1:] != t_key[:-1]])
        ends = np.r_[starts[1:], len(t_key)]
        spans = zip(starts.tolist(), ends.tolist(), strict=True)
        bounds = dict(zip(t_key[starts].tolist(), spans, strict=True))
        for r in range(len(nodes)):
            span = bounds.get(int(own[r]))
            if span is None:
                continue
            lo, hi = span
            pos = lo + int(np.searchsorted(t_frame[lo:hi], frames[r], side="right")) - 1
            if pos >= lo and t_frame[pos] == frames[r]:
                online[r], final[r] = t_online[pos], t_final[pos]
                continue
            if pos >= lo:
                online[r] = t_online[pos]
            final[r] = majority[int(own[r])]
        return online, final


def _majority(table: pd.DataFrame) -> dict[int, int]:
    """``node · 10⁶ + track -> final label`` most often given to the local track (ties:
    the smallest label)."""
    n = table.groupby(["node", "track", "final"]).size().reset_index(name="n")
    n = n.sort_values(["node", "track", "n", "final"], ascending=[True, True, False, True])
    first = n.drop_duplicates(["node", "track"])
    keys = first["node"].to_numpy() * key_to_global((1, 0)) + first["track"].to_numpy()
    return dict(zip(keys.tolist(), first["final"].tolist(), strict=True))


def detections_on_ground(
    tracker: GroundTracker, detections: Detections
) -> tuple[np.ndarray, np.ndarray]:
    """Ground positions ``(n, 2)`` m and covariances ``(n, 2, 2)`` m² of a frame's detections.

    Measured as the node's ground-plane tracker measures them (its current estimated view,
    foot-point noise, range limit and foot-point floor), plus the covariance of the
    *absolute* pose error, which the centre must allow for when it compares cameras. NaN
    rows where a position cannot be measured. The tracker's drop counters are not touched.
    """
    view = tracker.view
    n = len(detections)
    if view is None or n == 0:
        return np.full((n, 2), np.nan), np.full((n, 2, 2), np.nan)
    m = back_project(
        detections.boxes,
        view,
        tracker.foot_sigma_u,
        tracker.foot_sigma_v,
        tracker.max_range,
        foot_offset=tracker.foot_offset,
        lean=True,
    )
    xy = np.where(m.valid[:, None], m.xy, np.nan)
    cov = np.full((n, 2, 2), np.nan)
    if m.valid.any():
        v = m.valid
        floor = getattr(tracker, "meas_floor", 0.0) ** 2 * np.eye(2)
        cov[v] = m.cov[v] + floor + pose_covariance(m.xy[v], view)
    return xy, cov
