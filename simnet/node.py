"""One sensor node: camera → detector → tracker each frame; galleries out and in."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from simnet.fusion.book import GalleryBook
from simnet.fusion.config import FusionConfig
from simnet.fusion.labels import GlobalLabels, global_to_key
from simnet.fusion.messages import GalleryMessage, MessageFormatError
from simnet.logs import RunLogs, boxes_columns
from simnet.network.base import Delivery, Network
from simnet.platform import Platform
from simnet.sensing.base import Sensor
from simnet.world.base import WorldState
from trackers.association import gallery_distance, match
from trackers.base import Tracker


@dataclass
class NodeStats:
    """Counters reported in the run summary."""

    frames: int = 0
    galleries_sent: int = 0
    galleries_received: int = 0
    bad_messages: int = 0
    matches: int = 0
    down_frames: int = 0
    extra: dict[str, int] = field(default_factory=dict)


class SensorNode:
    """A camera node and its local state.

    Parameters
    ----------
    index : int
        Position of the sensor in the scenario's list (used in global ids).
    sensor : Sensor
    platform : Platform
    tracker : Tracker
    fusion : FusionConfig
    network : Network
    logs : RunLogs
    """

    def __init__(
        self,
        index: int,
        sensor: Sensor,
        platform: Platform,
        tracker: Tracker,
        fusion: FusionConfig,
        network: Network,
        logs: RunLogs,
        keep_state_on_recovery: bool = False,
    ) -> None:
        self.index = index
        self.id = sensor.sensor_id
        self.sensor = sensor
        self.platform = platform
        self.tracker = tracker
        self.fusion = fusion
        self.network = network
        self.logs = logs
        self.labels = GlobalLabels()
        self.up = True
        self.keep_state_on_recovery = keep_state_on_recovery
        self.batch = 0
        self.frame = 0
        self.book = GalleryBook()
        self.stats = NodeStats()
        self.dt = 1.0 / sensor.fps

    # --- frames ---------------------------------------------------------------------------

    def on_frame(self, frame: int, t: float, world: WorldState) -> None:
        """Take and process frame ``frame`` at time ``t``."""
        if not self.up:
            self.stats.down_frames += 1
            return
        pose = self.platform.pose(t)
        obs = self.sensor.observe(frame, t, pose, world)
        out = self.tracker.step(obs.detections, self.dt)
        self.frame = frame
        self.book.update(frame, out, obs.detections)
        self.stats.frames += 1
        self._log(frame, t, obs, out)
        if self.fusion.policy != "none" and frame % self.fusion.period_frames == 0:
            self.send_gallery(t)

    def _log(self, frame: int, t: float, obs, out) -> None:  # type: ignore[no-untyped-def]
        logs, cam = self.logs, self.id
        m = len(obs.truth_ids)
        logs.truth.append(
            m,
            camera=cam,
            frame=frame,
            time=t,
            person_id=obs.truth_ids,
            visibility=obs.truth_visibility,
            x=obs.truth_xy[:, 0],
            y=obs.truth_xy[:, 1],
            **boxes_columns(obs.truth_boxes),
        )
        dets = obs.detections
        logs.detections.append(
            len(dets),
            camera=cam,
            frame=frame,
            time=t,
            det_index=np.arange(len(dets)),
            score=dets.scores,
            person_id=obs.det_person,
            **boxes_columns(dets.boxes),
        )
        gids = np.array([self.labels.global_id(self.index, int(k)) for k in out.track_ids])
        logs.tracks.append(
            len(out),
            camera=cam,
            frame=frame,
            time=t,
            track_id=out.track_ids,
            global_id=gids.astype(np.int64),
            **boxes_columns(out.boxes),
        )

    # --- fusion ---------------------------------------------------------------------------

    def send_gallery(self, t: float) -> None:
        """Encode the tracker's current galleries and broadcast them to the neighbours."""
        snap = self.gallery()
        self.batch += 1
        if len(snap) == 0:
            return
        gids = np.array([self.labels.global_id(self.index, int(k)) for k in snap.track_ids])
        msg = GalleryMessage(
            sender=self.index,
            batch=self.batch,
            created_at=t,
            local_ids=snap.track_ids,
            global_ids=gids,
            last_frames=snap.last_frames,
            boxes=snap.last_boxes.astype(np.float32),
            counts=snap.counts,
            bins=snap.bins,
            precision=self.fusion.precision,
        )
        self.network.send(self.id, msg.encode(), "gallery")
        self.stats.galleries_sent += 1

    def on_delivery(self, delivery: Delivery) -> None:
        """Associate a received gallery with the node's own tracks and unite labels."""
        if not self.up or delivery.kind != "gallery":
            return
        try:
            msg = GalleryMessage.decode(delivery.payload)
        except MessageFormatError:
            self.stats.bad_messages += 1
            return
        self.stats.galleries_received += 1
        for local, gid in zip(msg.local_ids, msg.global_ids, strict=True):
            self.labels.union((msg.sender, int(local)), global_to_key(int(gid)))
        own = self.gallery()
        if len(own) == 0 or len(msg) == 0 or own.bins.shape[1:] != msg.bins.shape[1:]:
            return
        dist = gallery_distance(own.bins, own.counts, msg.bins, msg.counts)
        rows, cols = match(dist, self.fusion.match_threshold)
        for r, c in zip(rows, cols, strict=True):
            mine = (self.index, int(own.track_ids[r]))
            self.labels.union(mine, (msg.sender, int(msg.local_ids[c])))
        self.stats.matches += len(rows)

    def gallery(self):  # type: ignore[no-untyped-def]
        """The node's galleries: the tracker's own if it keeps any, else the book's."""
        snap = self.tracker.gallery()
        return snap if len(snap) else self.book.snapshot(self.frame)

    # --- failures -------------------------------------------------------------------------

    def set_up(self, up: bool) -> None:
        """Crash (False) or recover (True); a recovering node restarts empty unless configured."""
        if up and not self.up and not self.keep_state_on_recovery:
            self.tracker.reset()
            self.book.clear()
            self.labels.clear_node(self.index)
        self.up = up
