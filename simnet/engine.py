"""The simulation engine: one ``simpy.Environment`` in simulated seconds.

Processes: one frame process per sensor (at its fps), a world/platform sampler for
the output tables, and whatever the network starts (topology changes, failures).
Message deliveries are network callbacks, not processes.
"""

from __future__ import annotations

import gc
import math
import time
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import simpy

from simnet.fusion.registration import BiasModel
from simnet.ground_view import ViewSource
from simnet.logs import MESSAGE_COLUMNS, RunLogs, TableSink, TableStore, spool_name
from simnet.network.base import Network
from simnet.network.factory import build_network
from simnet.network.model import PacketNetwork
from simnet.node import SensorNode
from simnet.platform import Platform, PlatformConfig
from simnet.rng import RngFactory
from simnet.scenario import LoadedScenario, Scenario
from simnet.sensing.base import Sensor
from simnet.sensing.batch import ViewBatch
from simnet.sensing.factory import build_sensor
from simnet.sensing.synthetic import SyntheticSensor
from simnet.world.base import World, WorldState
from simnet.world.factory import build_world
from trackers import make_tracker
from trackers.ground_camera import ViewAware
from trackers.ground_sort import GroundTracker

ProgressFn = Callable[[float], None]


@contextmanager
def frozen_heap() -> Iterator[None]:
    """Leave every object that exists now out of the garbage collector's scans until the
    block ends (:func:`gc.freeze`, then :func:`gc.unfreeze`).

    A built simulation holds hundreds of thousands of long-lived objects (1000 nodes:
    ~390 k); every full collection during the run would walk them all again. Collection
    order never changes results. Nothing is done if the caller has frozen objects already
    (unfreezing would release theirs too).
    """
    if gc.get_freeze_count():
        yield
        return
    gc.freeze()
    try:
        yield
    finally:
        gc.unfreeze()


@dataclass
class RunResult:
    """Everything a run produced, in memory."""

    scenario: Scenario
    tables: Mapping[str, pd.DataFrame]
    network_summary: dict[str, Any]
    node_stats: dict[str, dict[str, int]]
    wall_time: float
    sim_events: int
    ground_dropped: dict[str, dict[str, int]] | None = None


class _WorldCache:
    """``World.state(t)`` computed once per distinct time, shared by all cameras."""

    def __init__(self, world: World) -> None:
        self.world = world
        self._t: float | None = None
        self._state: WorldState | None = None

    def state(self, t: float) -> WorldState:
        if self._t != t or self._state is None:
            self._state = self.world.state(t)
            self._t = t
        return self._state


class Simulation:
    """Builds every component of a scenario on one SimPy clock.

    Parameters
    ----------
    loaded : LoadedScenario
        A validated scenario and its base folder.
    spool : Path, optional
        Existing folder the truth, detections, tracks, world and platforms tables (and the
        messages of a packet network, in send-time order) stream to as Parquet row groups
        while the run goes (bounded memory; ``RunResult.tables`` then reads them from
        there). None keeps every table in memory.
    """

    def __init__(self, loaded: LoadedScenario, spool: Path | None = None) -> None:
        sc = loaded.scenario
        self.scenario = sc
        self.env = simpy.Environment()
        self.rngs = RngFactory(sc.seed)
        self.spool = None if spool is None else Path(spool)
        self.ground_outputs = ground_outputs(sc)
        self.logs = RunLogs(self.spool, ground=self.ground_outputs)
        base = loaded.base_dir
        self.world = build_world(sc.world, self.rngs, base)
        self.world_cache = _WorldCache(self.world)
        self.platforms = {s.id: self._platform(s.id, s.platform, base) for s in sc.sensors}
        ids = [s.id for s in sc.sensors]
        self.network: Network = build_network(
            self.env,
            sc.network,
            ids,
            self.rngs,
            position_fn=lambda node, t: self.platforms[node].mobility.position(t),
            base_dir=base,
        )
        self.messages_file: Path | None = None
        if self.spool is not None and isinstance(self.network, PacketNetwork):
            self.messages_file = self.network.stream_records(self.spool)  # sorted by send time
        self.nodes: list[SensorNode] = []
        keep = sc.network.failures.keep_state_on_recovery
        self.frames = {s.id: sc.tracker.frame_for(s.platform) for s in sc.sensors}
        for i, s in enumerate(sc.sensors):
            sensor = build_sensor(s, i, sc.world, self.world, self.rngs, base)
            frame = self.frames[s.id]
            tracker = make_tracker(
                sc.tracker.id, sc.tracker.params, rng=self.rngs(f"tracker/{s.id}"), frame=frame
            )
            needs = isinstance(tracker, ViewAware) and tracker.needs_view
            views = None
            if needs or (self.ground_outputs and isinstance(sensor, SyntheticSensor)):
                views = self._views(s.id, sensor)
            node = SensorNode(
                i,
                sensor,
                self.platforms[s.id],
                tracker,
                sc.fusion,
                self.network,
                self.logs,
                rng=self.rngs(f"fusion/{s.id}"),
                keep_state_on_recovery=keep,
                views=views,
            )
            self.network.attach(s.id, node.on_delivery)
            self.nodes.append(node)
        self._by_id = {n.id: n for n in self.nodes}
        self._registration(sc)
        self.view_batch = self._view_batch()
        self.network.on_node_state(self._node_state)

    def _registration(self, sc: Scenario) -> None:
        """Give every node the platforms' configured GNSS bias models (registration on)."""
        if not sc.fusion.registration.enabled:
            return
        models = {}
        for i, s in enumerate(sc.sensors):
            err = self.platforms[s.id].pose_error.cfg
            models[i] = BiasModel(err.bias_sigma, err.bias_tau)
        for node in self.nodes:
            node.agent.set_bias_models(models)
        nodes = list(self.nodes)
        self.network.summary_hooks.append(
            ("registration", lambda: {n.id: n.agent.registration_summary() for n in nodes})
        )

    def _platform(self, sid: str, cfg: PlatformConfig, base: Any) -> Platform:
        """One platform; its pose-error stream is drawn only when it has a pose error."""
        err = cfg.resolved_pose_error()
        err_rng = None if not err.has_noise() else self.rngs(f"pose_error/{sid}")
        return Platform(cfg, self.rngs(f"platform/{sid}"), base, err_rng)

    def _views(self, sid: str, sensor: Sensor) -> ViewSource:
        """The estimated camera views of a synthetic camera (intrinsics known)."""
        if not isinstance(sensor, SyntheticSensor):
            raise ValueError(
                f"sensor {sid!r}: ground-plane tracking needs a synthetic camera "
                "(dataset replays have no calibration here)"
            )
        return ViewSource(self.platforms[sid], sensor.intr, 1.0 / sensor.fps)

    def _view_batch(self) -> ViewBatch | None:
        """One :class:`ViewBatch` over the synthetic cameras (None with fewer than two)."""
        synthetic = [n for n in self.nodes if isinstance(n.sensor, SyntheticSensor)]
        if len(synthetic) < 2:
            return None
        sensors = [n.sensor for n in synthetic]
        platforms = [n.platform for n in synthetic]
        batch = ViewBatch(
            sensors,  # type: ignore[arg-type]
            lambda j, t: platforms[j].pose(t),
            self.world_cache.state,
        )
        for j, node in enumerate(synthetic):
            node.view_batch, node.batch_index = batch, j
        return batch

    def _node_state(self, node: str, up: bool) -> None:
        self._by_id[node].set_up(up)

    # --- processes ------------------------------------------------------------------------

    def _frames(self, node: SensorNode):  # type: ignore[no-untyped-def]
        sensor, env, end = node.sensor, self.env, self.scenario.duration
        k = 1
        batch, j = node.view_batch, node.batch_index
        while sensor.n_frames is None or k <= sensor.n_frames:
            t = (k - 1) / sensor.fps + sensor.offset
            if t >= end:
                if batch is not None:
                    batch.set_due(j, math.nan)
                return
            if batch is not None:
                batch.set_due(j, t)  # cameras due at the same time share one view pass
            if t > env.now:
                yield env.timeout(t - env.now)
            node.on_frame(k, t, self.world_cache.state(t))
            k += 1

    def _sampler(self, rate: float):  # type: ignore[no-untyped-def]
        env, end, k = self.env, self.scenario.duration, 0
        while True:
            t = k / rate
            if t >= end:
                return
            if t > env.now:
                yield env.timeout(t - env.now)
            self._sample(t)
            k += 1

    def _sample(self, t: float) -> None:
        state = self.world_cache.state(t)
        n = len(state)
        self.logs.world.append(
            n,
            time=t,
            person_id=state.ids,
            x=state.xy[:, 0],
            y=state.xy[:, 1],
            heading=state.heading,
        )
        for sid, plat in self.platforms.items():
            p, e = plat.pose(t), plat.estimated_pose(t)
            self.logs.platforms.append(  # angles in degrees, like the scenario's pose
                1,
                time=t,
                sensor=sid,
                x=p.x,
                y=p.y,
                z=p.z,
                yaw=math.degrees(p.yaw),
                pitch=math.degrees(p.pitch),
                roll=math.degrees(p.roll),
                est_x=e.x,
                est_y=e.y,
                est_z=e.z,
                est_yaw=math.degrees(e.yaw),
                est_pitch=math.degrees(e.pitch),
                est_roll=math.degrees(e.roll),
            )

    # --- run ------------------------------------------------------------------------------

    def run(self, progress: ProgressFn | None = None, steps: int = 100) -> RunResult:
        """Run to the scenario's duration; ``progress(t)`` is called ``steps`` times."""
        start = time.perf_counter()
        env, end = self.env, self.scenario.duration
        for node in self.nodes:
            if node.view_batch is not None:  # every camera's first frame is due before any runs
                node.view_batch.set_due(node.batch_index, node.sensor.offset)
            env.process(self._frames(node))
        if self.scenario.output.world_rate > 0:
            env.process(self._sampler(self.scenario.output.world_rate))
        with frozen_heap():
            self.network.start()
            for i in range(1, steps + 1):
                env.run(until=end * i / steps)
                if progress is not None:
                    progress(env.now)
            self.network.finish()
            for node in self.nodes:
                node.agent.finish()
            wall = time.perf_counter() - start
            return self._result(wall)

    def _final_ids(self, tracks: pd.DataFrame) -> pd.DataFrame:
        """Add ``final_global_id``: each node's label of its track at the end of the run."""
        final = np.zeros(len(tracks), np.int64)
        cams = tracks["camera"].to_numpy()
        ids = tracks["track_id"].to_numpy()
        for node in self.nodes:
            mask = cams == node.id
            if mask.any():
                uniq, inv = np.unique(ids[mask], return_inverse=True)
                final[mask] = node.final_global_ids(uniq)[inv]
        centre = next((n.agent.centre for n in self.nodes if n.agent.centre is not None), None)
        if centre is not None:  # policy central: the fusion centre's labels are the result
            index = {n.id: n.index for n in self.nodes}
            nodes = np.array([index[c] for c in cams], np.int64)
            online, final = centre.relabel(nodes, tracks["frame"].to_numpy(), ids)
            tracks["global_id"] = online
        tracks.insert(tracks.columns.get_loc("global_id") + 1, "final_global_id", final)
        return tracks

    def _messages(self) -> pd.DataFrame:
        """The ``messages`` table in the documented column order, sorted by send time."""
        table = self.network.records_frame()
        extra = [c for c in ("attempts",) if c in table.columns]  # shared medium only
        table = table[[*MESSAGE_COLUMNS, *extra]].astype(
            {c: t for c, t in MESSAGE_COLUMNS.items() if t is not object}
        )
        return table.sort_values(["sent_at", "id", "dst"], kind="stable").reset_index(drop=True)

    def _spooled_tracks(self) -> Path:
        """Rewrite the streamed tracks row group by row group with ``final_global_id``."""
        assert self.spool is not None
        partial = self.spool / spool_name("tracks")
        out = self.spool / "tracks.parquet"
        sink = TableSink(out)
        source = pq.ParquetFile(partial)
        for k in range(source.num_row_groups):
            sink.write(self._final_ids(source.read_row_group(k).to_pandas()))
        if source.num_row_groups == 0:
            sink.write(self._final_ids(source.read().to_pandas()))
        sink.close()
        partial.unlink()
        return out

    def _tables(self) -> Mapping[str, pd.DataFrame]:
        logs = self.logs
        if self.spool is None:
            tables = {
                "truth": logs.truth.to_frame(),
                "detections": logs.detections.to_frame(),
                "tracks": self._final_ids(logs.tracks.to_frame()),
                "messages": self._messages(),
                "world": logs.world.to_frame(),
                "platforms": logs.platforms.to_frame(),
            }
            if self.ground_outputs:
                tables["ground"] = logs.ground.to_frame()
            return tables
        logs.close()
        files = {n: self.spool / spool_name(n) for n in logs.streamed if n != "tracks"}
        files["tracks"] = self._spooled_tracks()
        memory = {}
        if self.messages_file is not None:
            assert isinstance(self.network, PacketNetwork)
            self.network.close_records()
            files["messages"] = self.messages_file
        else:
            memory["messages"] = self._messages()
        order = ("truth", "detections", "tracks", "messages", "world", "platforms", "ground")
        return TableStore(memory, {n: files[n] for n in order if n in files}, scratch=self.spool)

    def _result(self, wall: float) -> RunResult:
        tables = self._tables()
        dropped = None
        if self.ground_outputs:
            dropped = {
                n.id: dict(n.tracker.dropped)
                for n in self.nodes
                if isinstance(n.tracker, GroundTracker)
            }
        stats = {n.id: {**vars(n.stats), **vars(n.agent.stats)} for n in self.nodes}
        return RunResult(
            self.scenario,
            tables,
            self.network.summary(),
            stats,
            wall,
            sim_events=sum(s["frames"] for s in stats.values()),
            ground_dropped=dropped,
        )


def ground_outputs(sc: Scenario) -> bool:
    """Whether a run records ground positions (``ground`` table and metrics): when a
    platform moves or a node tracks on the ground, so runs of fixed cameras keep their
    outputs."""
    return any(
        s.platform.moving or sc.tracker.frame_for(s.platform) == "ground" for s in sc.sensors
    )


def run_scenario(loaded: LoadedScenario, progress: ProgressFn | None = None) -> RunResult:
    """Build and run ``loaded``; see :class:`Simulation`."""
    return Simulation(loaded).run(progress)
