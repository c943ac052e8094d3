"""One sensor node: camera → detector → tracker each frame; fusion every T frames."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import partial

import numpy as np

from simnet.fusion.agent import FusionAgent
from simnet.fusion.central import detections_on_ground
from simnet.fusion.config import FusionConfig
from simnet.ground_view import ViewSource, boxes_on_ground, shared_states
from simnet.logs import RunLogs, boxes_columns
from simnet.network.base import Delivery, Network
from simnet.platform import Platform
from simnet.sensing.base import Observation, Sensor
from simnet.sensing.batch import ViewBatch
from simnet.sensing.synthetic import SyntheticSensor
from simnet.world.base import WorldState
from trackers.base import Tracker
from trackers.ground_camera import CameraView, ViewAware
from trackers.ground_sort import GroundTracker
from trackers.types import GallerySnapshot, TrackFrame


def track_hold_frames(tracker: Tracker, dt: float, keep_state: bool) -> int | None:
    """Most frames after a track's last match at which ``tracker`` may match it again.

    SORT-like trackers drop a track after ``max_age`` missed steps, ground trackers after
    ``max_coast`` s (their in-view miss count alone does not bound it); the tracker steps
    once per frame (``dt`` s) while the node is up. None when unknown (another tracker,
    or a node that keeps its tracker across a crash, whose steps then pause): the node's
    track book is then never trimmed.
    """
    if keep_state:
        return None
    if isinstance(tracker, GroundTracker):
        coast = getattr(tracker, "max_coast", None)
        return None if coast is None else math.ceil(float(coast) / dt) + 2
    age = getattr(tracker, "max_age", None)
    return int(age) + 2 if isinstance(age, int | np.integer) else None


@dataclass
class NodeStats:
    """Counters reported in the run summary."""

    frames: int = 0
    down_frames: int = 0
    restarts: int = 0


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
    rng : numpy.random.Generator
        The node's fusion stream (random gallery bins).
    keep_state_on_recovery : bool
        Keep tracker and fusion state across a crash instead of restarting empty.
    views : ViewSource, optional
        The camera's estimated views; given, the node passes them to a tracker that uses
        the pose and logs every reported track's ground position (the ``ground`` table).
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
        rng: np.random.Generator,
        keep_state_on_recovery: bool = False,
        views: ViewSource | None = None,
    ) -> None:
        self.index = index
        self.id = sensor.sensor_id
        self.sensor = sensor
        self.platform = platform
        self.tracker = tracker
        self.period = fusion.period_frames
        self.logs = logs
        self.up = True
        self.keep_state_on_recovery = keep_state_on_recovery
        self.stats = NodeStats()
        self.dt = 1.0 / sensor.fps
        self.agent = FusionAgent(index, self.id, fusion, network, rng)
        self.id_offset = 0  # local ids after a restart continue above every earlier id
        self.max_id = 0
        self.views = views
        self.feeds_view = isinstance(tracker, ViewAware) and tracker.needs_view
        if self.feeds_view and views is None:
            raise ValueError(f"sensor {self.id!r}: the tracker needs the camera's pose")
        if isinstance(tracker, GroundTracker):
            self.agent.ground_fn = self._ground_states
            self.agent.det_ground_fn = partial(detections_on_ground, tracker)
        self.agent.use_tracker_galleries(tracker.gallery_spec(), self._tracker_gallery)
        self.agent.hold_frames = track_hold_frames(tracker, self.dt, keep_state_on_recovery)
        self.view_batch: ViewBatch | None = None  # set by the engine (cameras batched by time)
        self.batch_index = -1

    def _tracker_gallery(self) -> GallerySnapshot:
        """The tracker's own galleries, with the node's track ids."""
        snap = self.tracker.gallery()
        return replace(snap, track_ids=snap.track_ids + self.id_offset)

    def _ground_states(self) -> tuple[np.ndarray, np.ndarray]:
        """The tracker's live ground states as wire rows (absolute pose error included)."""
        assert isinstance(self.tracker, GroundTracker) and self.tracker.view is not None
        ids, x, P = self.tracker.ground_states()
        return ids + self.id_offset, shared_states(x, P, self.tracker.view)

    # --- frames ---------------------------------------------------------------------------

    def on_frame(self, frame: int, t: float, world: WorldState) -> None:
        """Take and process frame ``frame`` at time ``t``."""
        if not self.up:
            self.stats.down_frames += 1
            return
        if self.view_batch is not None and isinstance(self.sensor, SyntheticSensor):
            seen = self.view_batch.view(self.batch_index, t)
            obs = self.sensor.empty_frame(seen)  # an empty view needs no pose
            if obs is None:
                obs = self.sensor.observe(frame, t, self.platform.pose(t), world, view=seen)
        else:
            obs = self.sensor.observe(frame, t, self.platform.pose(t), world)
        view = None
        if self.feeds_view:
            assert self.views is not None and isinstance(self.tracker, ViewAware)
            view = self.views.view(t)
            self.tracker.set_view(view)
        raw = self.tracker.step(obs.detections, self.dt)
        out = raw  # no tracks: nothing to renumber
        if len(raw):
            out = TrackFrame(raw.track_ids + self.id_offset, raw.boxes, raw.det_index)
            self.max_id = max(self.max_id, int(out.track_ids.max()))
        self.agent.observe(frame, t, out, obs.detections)
        self.stats.frames += 1
        if len(out) or len(obs.detections) or len(obs.truth_ids):
            self._log(frame, t, obs, out)
        if self.views is not None and len(out):
            # the estimated view only when a track is placed on the ground (its pose-error
            # stream draws by time index, so skipping frames does not change what it draws)
            self._log_ground(frame, t, out, view if view is not None else self.views.view(t))
        if self.agent.batch_due(frame):
            self.agent.tick(frame, t)

    def _log(self, frame: int, t: float, obs: Observation, out: TrackFrame) -> None:
        logs, cam = self.logs, self.id
        logs.truth.append(
            len(obs.truth_ids),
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
        logs.tracks.append(
            len(out),
            camera=cam,
            frame=frame,
            time=t,
            track_id=out.track_ids,
            global_id=self.agent.global_ids(out.track_ids),
            **boxes_columns(out.boxes),
        )

    def _log_ground(self, frame: int, t: float, out: TrackFrame, view: CameraView) -> None:
        """Ground positions of the reported tracks: the filter's for ground trackers, the
        back-projected box foot point for image trackers."""
        if isinstance(self.tracker, GroundTracker):
            xy = self.tracker.reported_ground
        else:
            xy = boxes_on_ground(out.boxes, view)
        ok = np.isfinite(xy).all(axis=1)
        self.logs.ground.append(
            int(ok.sum()),
            camera=self.id,
            frame=frame,
            time=t,
            track_id=out.track_ids[ok],
            x=xy[ok, 0],
            y=xy[ok, 1],
        )

    # --- network and failures -------------------------------------------------------------

    def on_delivery(self, delivery: Delivery) -> None:
        """A message arrived from the network."""
        if self.up:
            self.agent.receive(delivery)

    def set_up(self, up: bool) -> None:
        """Crash (False) or recover (True); a recovering node restarts empty unless configured.

        A restarted tracker numbers its tracks from 1 again; the node shifts them above
        every id it used before, so ``(node, track)`` keys stay unique over the run.
        """
        if up and not self.up and not self.keep_state_on_recovery:
            self.tracker.reset()
            self.agent.reset()
            self.id_offset = self.max_id
            self.stats.restarts += 1
        self.up = up

    def final_global_ids(self, track_ids: np.ndarray) -> np.ndarray:
        """Global ids of local tracks as this node labels them at the end of the run."""
        return self.agent.global_ids(track_ids)
