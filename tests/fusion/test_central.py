"""The ``central`` policy: one multi-camera tracker at a fusion centre, over the network."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from simnet.engine import Simulation
from simnet.fusion.agent import FusionAgent
from simnet.fusion.central import FusionCentre, centre_params, centre_spec
from simnet.fusion.config import FusionConfig
from simnet.fusion.labels import key_to_global
from simnet.fusion.messages import ObservationMessage
from simnet.scenario import load_scenario
from trackers.multicam import CameraFrame, MultiCameraTracker
from trackers.types import Detections, TrackFrame

TOY = """
name: central_toy
seed: 4
duration: 30
world:
  kind: walkway
  points: {west: [0, 20], east: [44, 20]}
  corridors: [{a: west, b: east, width: 3}]
  entries: [{point: west, rate: 0.15}, {point: east, rate: 0.15}]
  warm_up: 30
  appearance: {preset: pets-cnn}
sensors:
  - id: cam_a
    platform: {kind: mast, pose: {x: 8, y: 29, z: 5, yaw: -90, pitch: -25}}
    camera: {fps: 5, width: 960, height: 540, hfov: 60}
    detector: {p_detect: 0.92, box_noise: 0.04, clutter_rate: 0.2}
  - id: cam_b
    platform: {kind: mast, pose: {x: 22, y: 11, z: 5, yaw: 90, pitch: -25}}
    camera: {fps: 5, width: 960, height: 540, hfov: 60}
    detector: {p_detect: 0.92, box_noise: 0.04, clutter_rate: 0.2}
  - id: cam_c
    platform: {kind: mast, pose: {x: 36, y: 29, z: 5, yaw: -90, pitch: -25}}
    camera: {fps: 5, width: 960, height: 540, hfov: 60}
    detector: {p_detect: 0.92, box_noise: 0.04, clutter_rate: 0.2}
network:
  topology: {kind: full}
  link: {latency: 0.05}
tracker: {id: sort, params: {max_age: 5, min_hits: 2}}
fusion:
  policy: central
  precision: fp32
  time_gating: true
  match_threshold: 0.6
  bin_distance: weighted
"""


def _run_recording(monkeypatch: pytest.MonkeyPatch, tmp: Path, sets: list[str]):  # type: ignore[no-untyped-def]
    """Run the 3-camera walkway toy (views 14 m apart, no overlap); record every
    (node, frame, time, detections, track frame) the fusion agents see."""
    seen: list[tuple[int, int, float, Detections, TrackFrame]] = []
    original = FusionAgent.observe

    def observe(self, frame, t, out, dets):  # type: ignore[no-untyped-def]
        seen.append((self.index, frame, t, dets, out))
        original(self, frame, t, out, dets)

    monkeypatch.setattr(FusionAgent, "observe", observe)
    path = tmp / "toy.yaml"
    path.write_text(TOY)
    loaded = load_scenario(path, sets)
    sim = Simulation(loaded)
    result = sim.run()
    return loaded.scenario, sim, result, seen


def _merged_labels(cfg: FusionConfig, n_nodes: int, seen: list) -> dict:  # type: ignore[type-arg]
    """One tracker over the merged detections of all cameras, in (time, camera, frame) order.

    Keypoints go through fp16 as on the wire; everything else is sent exactly (fp32)."""
    tracker: MultiCameraTracker | None = None
    by_row: dict[tuple[int, int, int], int] = {}
    online: dict[tuple[int, int, int], int] = {}
    for node, frame, t, dets, out in sorted(seen, key=lambda r: (r[2], r[0], r[1])):
        if dets.features is None or len(dets) == 0:
            continue
        if tracker is None:
            tracker = MultiCameraTracker(
                n_nodes, centre_spec(cfg), centre_params(cfg), dets.features.shape[1]
            )
        kp = None if dets.keypoints is None else dets.keypoints.astype(np.float16)
        sent = Detections(dets.boxes.astype(np.float32), dets.scores, dets.features, kp)
        tracklets, ident = tracker.step(CameraFrame(node, t, sent))
        matched = out.det_index >= 0
        pairs = zip(out.track_ids[matched].tolist(), out.det_index[matched].tolist(), strict=True)
        for tid, j in pairs:
            by_row[(node, frame, tid)] = int(tracklets[j])
            online[(node, frame, tid)] = int(ident[j])
    assert tracker is not None
    keys = list(by_row)
    final = tracker.identity_of(np.array([by_row[k] for k in keys]))
    base = key_to_global((n_nodes, 0))
    return {k: (base + online[k], base + int(f)) for k, f in zip(keys, final, strict=True)}


def test_central_equals_one_tracker_over_the_merged_detections(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    scenario, _, result, seen = _run_recording(monkeypatch, tmp_path, [])
    expected = _merged_labels(scenario.fusion, len(scenario.sensors), seen)
    tracks = result.tables["tracks"]
    index = {s.id: i for i, s in enumerate(scenario.sensors)}
    got = {
        (index[c], int(f), int(k)): (int(g), int(fg))
        for c, f, k, g, fg in tracks[
            ["camera", "frame", "track_id", "global_id", "final_global_id"]
        ].itertuples(index=False)
    }
    assert got == expected
    central = result.network_summary["central"]
    assert central["frames_late"] == 0
    assert central["frames_tracked"] == central["frames_received"] > 0
    # not vacuous: people were linked across cameras
    cams_per_label = tracks.groupby("final_global_id")["camera"].nunique()
    assert (cams_per_label >= 2).sum() >= 3
    # the other nodes' detections crossed the network as observation messages
    messages = result.tables["messages"]
    sent = messages[messages["kind"] == "detections"]
    assert set(sent["src"]) == {"cam_b", "cam_c"} and set(sent["dst"]) == {"cam_a"}


def test_late_detections_are_dropped_and_cost_identity(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    """With no reorder buffer and a latency above the frame interval, every remote frame
    arrives after a later frame of the centre's own camera was tracked."""
    sets = ["fusion.central.lag_s=0", "duration=15", "network.link.latency=0.25"]
    _, _, result, _ = _run_recording(monkeypatch, tmp_path, sets)
    central = result.network_summary["central"]
    tracks = result.tables["tracks"]
    remote = tracks["camera"] != "cam_a"
    unshared = tracks["global_id"] < key_to_global((3, 0))  # rows the centre never labelled
    # a remote frame is tracked only when the centre's camera saw no one in between
    assert central["frames_late"] > 0.25 * central["frames_received"]
    assert unshared[remote].mean() > 0.25
    assert not unshared[~remote].any()


# --- the multi-camera tracker on hand-built frames -------------------------------------------


def _unit(v: np.ndarray) -> np.ndarray:
    return (v / np.linalg.norm(v, axis=-1, keepdims=True)).astype(np.float32)


def _frame(cam: int, t: float, boxes: list, feats: np.ndarray, ground=None) -> CameraFrame:  # type: ignore[no-untyped-def]
    b = np.array(boxes, np.float64).reshape(-1, 4)
    cov = None if ground is None else np.tile(0.04 * np.eye(2), (len(b), 1, 1))
    xy = None if ground is None else np.array(ground, np.float64).reshape(-1, 2)
    # shoulders and hips of a person facing the camera: a defined S2T ratio (one bin here)
    kp = np.array([[0.3, 0.2, 1], [0.7, 0.2, 1], [0.35, 0.55, 1], [0.65, 0.55, 1]])
    keypoints = b[:, None, :2] + kp[None, :, :2] * b[:, None, 2:]
    keypoints = np.concatenate([keypoints, np.ones((len(b), 4, 1))], axis=2)
    return CameraFrame(cam, t, Detections(b, np.ones(len(b)), feats, keypoints), xy, cov)


def _tracker(**kw: object) -> MultiCameraTracker:
    cfg = FusionConfig(bins=1, **kw)  # type: ignore[arg-type]
    return MultiCameraTracker(3, centre_spec(cfg), centre_params(cfg), 4)


A, B = _unit(np.array([1.0, 0.1, 0, 0])), _unit(np.array([0.0, 0.1, 1, 0]))


def test_a_person_walking_from_one_camera_to_another_keeps_one_identity() -> None:
    tr = _tracker(match_threshold=0.3, time_gating=True)
    ids = []
    for k in range(8):  # A in camera 0, moving right
        ids.append(tr.step(_frame(0, 0.1 * k, [[100 + 2 * k, 100, 40, 100]], A[None]))[1][0])
    for k in range(8):  # later, A in camera 1 and B beside it
        f = _frame(2, 5 + 0.1 * k, [[300, 100, 40, 100], [600, 100, 40, 100]], np.stack([A, B]))
        _, ident = tr.step(f)
        ids.append(ident[0])
        assert ident[1] != ident[0]
    # camera 2's tracklet of A is linked once it has min_track_features (5) detections
    assert ids[:8] == [1] * 8
    assert ids[8:12] != [1] * 4 and ids[12:] == [1] * 4
    assert tr.links == 1 and tr.n_identities == 3


def test_time_gating_refuses_a_person_seen_twice_at_once() -> None:
    tr = _tracker(match_threshold=0.3, time_gating=True)
    for k in range(10):  # the same looks at the same time in two non-overlapping cameras
        f0 = _frame(0, 0.1 * k, [[100, 100, 40, 100]], A[None])
        f1 = _frame(1, 0.1 * k, [[100, 100, 40, 100]], A[None])
        tr.step(f0)
        tr.step(f1)
    assert tr.links == 0
    assert tr.identity_of(np.array([1, 2])).tolist() == [1, 2]


def test_overlapping_cameras_share_one_ground_tracklet() -> None:
    tr = _tracker()
    for k in range(6):  # one person at (5 + 0.1k, 5) seen by cameras 0 and 1, one at (15, 5)
        x = 5 + 0.1 * k
        a = tr.step(_frame(0, 0.2 * k, [[100, 100, 40, 100]], A[None], ground=[[x, 5.0]]))
        b = tr.step(
            _frame(
                1,
                0.2 * k,
                [[500, 80, 30, 80], [10, 10, 30, 80]],
                np.stack([A, B]),
                ground=[[x + 0.05, 5.0], [15.0, 5.0]],
            )
        )
        assert a[0][0] == b[0][0] == 1 and b[0][1] == 2
    assert tr.n_identities == 2


# --- relabelling the tracks table --------------------------------------------------------------


def _obs(sender: int, frame: int, t: float, tracks: list[int], feats: np.ndarray):  # type: ignore[no-untyped-def]
    n = len(tracks)
    boxes = np.tile(np.array([[100.0, 100.0, 40.0, 100.0]], np.float32), (n, 1))
    boxes[:, 0] += 200 * np.arange(n)
    return ObservationMessage(
        sender, frame, t, np.array(tracks, np.int64), boxes, np.ones(n, np.float32), feats
    )


def test_rows_without_a_tracked_detection_take_the_track_s_labels() -> None:
    centre = FusionCentre(2, FusionConfig(bins=1, policy="central"))
    for k in range(1, 5):
        centre.add(_obs(0, k, 0.1 * k, [7], A[None]))
    centre.finish()
    base = key_to_global((2, 0))
    nodes = np.array([0, 0, 0, 1])
    frames = np.array([2, 9, 0, 3])  # tracked; after the last tracked one; before any
    tracks = np.array([7, 7, 7, 4])  # node 1's track 4 was never seen by the centre
    online, final = centre.relabel(nodes, frames, tracks)
    assert online.tolist() == [base + 1, base + 1, 7, key_to_global((1, 4))]
    assert final.tolist() == [base + 1, base + 1, base + 1, key_to_global((1, 4))]


def test_a_frame_older_than_one_already_tracked_is_late() -> None:
    centre = FusionCentre(2, FusionConfig(bins=1, policy="central"))
    centre.add(_obs(0, 5, 1.0, [1], A[None]))
    centre.advance(1.0 + centre.lag)
    centre.add(_obs(1, 4, 0.9, [1], B[None]))  # taken before the tracked frame: too late
    centre.add(_obs(1, 6, 1.1, [1], B[None]))
    centre.finish()
    assert (centre.stats.frames_late, centre.stats.frames_tracked) == (1, 2)


def test_an_unknown_centre_node_is_an_input_error(tmp_path: Path) -> None:
    from simnet.errors import InputError

    path = tmp_path / "toy.yaml"
    path.write_text(TOY)
    with pytest.raises(InputError) as err:
        load_scenario(path, ["fusion.central.node=cam_x"])
    assert "fusion.central.node" in str(err.value) and "unknown node 'cam_x'" in str(err.value)
