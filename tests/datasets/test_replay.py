"""Dataset worlds and replay sensors on the real TUD-Stadtmitte sequence."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pydantic import TypeAdapter

from simnet.datasets.assign import assign_identities
from simnet.datasets.root import data_root, resolve
from simnet.errors import InputError
from simnet.rng import RngFactory
from simnet.sensing.camera import clip_boxes
from simnet.sensing.config import SensorConfig
from simnet.sensing.factory import build_sensor
from simnet.sensing.replay import ReplaySensor, clutter_identity, iter_frames, replay_sequence
from simnet.world.config import WorldConfig
from simnet.world.factory import build_world
from simnet.world.replay import DatasetWorld
from trackers.orientation import s2t_ratio

TUD = {"kind": "dataset", "format": "mot", "sequence": "mot15/TUD-Stadtmitte"}


def build(data_root: Path, sources: list[dict], world: dict | None = None, seed: int = 0):
    wc = TypeAdapter(WorldConfig).validate_python({**(world or TUD), "root": str(data_root)})
    rngs = RngFactory(seed)
    w = build_world(wc, rngs, Path("."))
    sensors = [
        build_sensor(SensorConfig(id=f"s{i}", source=src), i, wc, w, rngs, data_root)
        for i, src in enumerate(sources)
    ]
    return w, sensors


def frames(sensor: ReplaySensor):
    yield from iter_frames(sensor)


def test_world_state_is_the_ground_truth_of_the_nearest_frame(data_root: Path) -> None:
    world, _ = build(data_root, [])
    assert isinstance(world, DatasetWorld)
    seq = world.camera(None)
    s = world.state(10 / 25 + 0.01)  # nearest frame: 11
    rows = seq.gt.at(11)
    np.testing.assert_array_equal(s.ids, np.sort(seq.gt.ids[rows]))
    order = np.argsort(seq.gt.ids[rows])
    np.testing.assert_allclose(s.xy, seq.gt.xy[rows][order])
    assert np.isfinite(s.heading).all() and np.isfinite(s.velocity).all()
    assert np.nanmedian(np.hypot(*s.velocity.T)) < 3.0  # walking speeds, m/s
    assert len(world.state(100.0)) == 0


def test_replayed_detections_carry_matched_identities(data_root: Path) -> None:
    world, (sensor,) = build(data_root, [{}])
    assert isinstance(sensor, ReplaySensor)
    seq = world.camera(None)
    assert sensor.n_frames == 179 and sensor.fps == 25.0
    n_det = n_truth = 0
    for k, obs in frames(sensor):
        g, d = seq.gt.at(k), seq.det.at(k)  # type: ignore[union-attr]
        np.testing.assert_array_equal(obs.truth_ids, seq.gt.ids[g])
        np.testing.assert_allclose(obs.detections.boxes, seq.det.boxes[d])  # type: ignore[union-attr]
        truth = clip_boxes(seq.gt.boxes[g], 640, 480)  # matched as logged: clipped to the image
        expected = assign_identities(seq.det.boxes[d], truth, seq.gt.ids[g])  # type: ignore[union-attr]
        np.testing.assert_array_equal(obs.det_person, expected)
        feats, kps = obs.detections.features, obs.detections.keypoints
        assert feats is not None and feats.shape == (len(expected), 128)
        assert kps is not None and kps.shape == (len(expected), 4, 3)
        n_det += len(expected)
        n_truth += len(obs.truth_ids)
    assert n_det == len(seq.det) and n_truth == len(seq.gt)  # type: ignore[arg-type]


def test_keypoints_follow_the_walking_direction(data_root: Path) -> None:
    """Walking away from the camera (box shrinking) gives S2T > 0, toward it S2T < 0."""
    world, (sensor,) = build(data_root, [{"detections": "gt"}])
    seq = world.camera(None)
    rel = seq.gt.rel_heading
    away, toward = np.cos(rel) > 0.7, np.cos(rel) < -0.7
    assert away.sum() > 50 and toward.sum() > 50
    signs: dict[str, list[float]] = {"away": [], "toward": []}
    for k, obs in frames(sensor):
        g = seq.gt.at(k)
        r = s2t_ratio(obs.detections.keypoints)
        for j, pid in enumerate(obs.det_person):
            if pid < 0 or not np.isfinite(r[j]):
                continue
            row = g.start + int(np.flatnonzero(seq.gt.ids[g] == pid)[0])
            if away[row]:
                signs["away"].append(r[j])
            elif toward[row]:
                signs["toward"].append(r[j])
    assert np.mean(np.array(signs["away"]) > 0) > 0.95
    assert np.mean(np.array(signs["toward"]) < 0) > 0.95


def test_gt_mode_uses_the_detector_model(data_root: Path) -> None:
    _, (sensor,) = build(data_root, [{"detections": "gt"}])
    sensor.detector = type(sensor.detector)(
        p_detect=1.0, clutter_rate=0.0, box_noise=0.0, min_visibility=0.0, full_visibility=0.0
    )
    for _, obs in frames(sensor):
        order = np.argsort(obs.det_person)
        np.testing.assert_array_equal(obs.det_person[order], np.sort(obs.truth_ids))
        got = obs.detections.boxes[order]
        np.testing.assert_allclose(got, obs.truth_boxes[np.argsort(obs.truth_ids)])


def test_virtual_cameras_and_time_windows(data_root: Path) -> None:
    sources = [{"split": {"count": 3, "index": k, "overlap": 0.1}} for k in range(3)]
    sources.append({"frames": [101, 400], "detections": "gt"})
    _, sensors = build(data_root, sources)
    ids = [set() for _ in sensors]
    for s, seen in zip(sensors, ids, strict=True):
        for _, obs in frames(s):
            seen.update(obs.truth_ids.tolist())
            assert (
                obs.detections.boxes[:, 0] + obs.detections.boxes[:, 2] <= s.image_size[0] + 1e-6
            ).all()
    assert sensors[0].image_size[0] < 640 and sensors[3].image_size == (640, 480)
    assert set().union(*ids[:3]) == set(range(1, 11))
    late = sensors[3]
    assert late.n_frames == 79 and late.offset == pytest.approx(100 / 25)


def test_features_from_a_file(data_root: Path, tmp_path: Path) -> None:
    seq_dir = resolve(data_root, "mot15/TUD-Stadtmitte")
    n = sum(1 for line in (seq_dir / "det" / "det.txt").read_text().splitlines() if line.strip())
    feats = np.random.default_rng(0).normal(size=(n, 16))
    np.save(tmp_path / "f.npy", feats)
    world, (sensor,) = build(data_root, [{"features": str(tmp_path / "f.npy")}])
    seq = world.camera(None)
    _, obs = next(frames(sensor))
    rows = seq.det.source_row[seq.det.at(1)]  # type: ignore[union-attr]
    want = feats[rows] / np.linalg.norm(feats[rows], axis=1, keepdims=True)
    np.testing.assert_allclose(obs.detections.features, want, rtol=1e-5)


def test_clutter_looks_alike_where_it_recurs() -> None:
    a = clutter_identity(np.array([[100.0, 100.0, 40.0, 100.0], [101.0, 99.0, 41.0, 101.0]]))
    b = clutter_identity(np.array([[400.0, 100.0, 40.0, 100.0]]))
    assert a[0] == a[1] != b[0] and a[0] > 10**12


def test_errors(data_root: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    with pytest.raises(InputError, match="unknown camera 'x'"):
        build(data_root, [{"camera": "x"}])
    with pytest.raises(InputError, match="does not exist") as err:
        build(data_root, [], world={**TUD, "sequence": "mot15/Nowhere"})
    assert err.value.key == "world.sequence"
    with pytest.raises(InputError, match="beyond"):
        build(data_root, [{"frames": [500, 600]}])
    monkeypatch.setenv("SIMNET_DATA", str(tmp_path))
    assert data_root_default() == tmp_path
    monkeypatch.delenv("NO_SUCH_VAR_SIMNET", raising=False)
    with pytest.raises(InputError, match="not set"):
        data_root_fn("${NO_SUCH_VAR_SIMNET}/data", Path("."))
    assert data_root_fn("rel/data", tmp_path) == tmp_path / "rel" / "data"


def data_root_default() -> Path:
    return data_root(None, Path("."))


def data_root_fn(root: str, base: Path) -> Path:
    return data_root(root, base)


def test_replay_sequence_helper_outside_scenarios(mot15: Path) -> None:
    a = replay_sequence(mot15 / "TUD-Campus", seed=4, appearance={"dim": 32})
    b = replay_sequence(mot15 / "TUD-Campus", seed=4, appearance={"dim": 32})
    n = 0
    for (k, oa), (_, ob) in zip(iter_frames(a), iter_frames(b), strict=True):
        np.testing.assert_array_equal(oa.detections.features, ob.detections.features)
        assert oa.detections.features.shape[1] == 32  # type: ignore[union-attr]
        n += len(oa.detections)
        assert k <= 71
    assert n == 321  # every det.txt row of TUD-Campus


def test_multicam_folders_share_identities(tmp_path: Path, data_root: Path) -> None:
    ini = "[Sequence]\nname=c\nframeRate=10\nseqLength=3\nimWidth=100\nimHeight=80\n"
    rows = {
        "camA": "1,1,10,10,5,20,1,1.0,2.0,0\n2,1,11,10,5,20,1,1.1,2.0,0\n",
        "camB": "2,1,40,10,5,20,1,1.1,2.0,0\n3,2,60,10,5,20,1,5.0,5.0,0\n",
    }
    for cam, text in rows.items():
        (tmp_path / "set" / cam / "gt").mkdir(parents=True)
        (tmp_path / "set" / cam / "seqinfo.ini").write_text(
            ini + ("timeOffset=0.1\n" if cam == "camB" else "")
        )
        (tmp_path / "set" / cam / "gt" / "gt.txt").write_text(text)
    world, sensors = build(
        tmp_path,
        [{"camera": "camA", "detections": "gt"}, {"camera": "camB", "detections": "gt"}],
        world={"kind": "dataset", "format": "multicam", "sequence": "set", "flavour": "mot15"},
    )
    assert list(world.cameras) == ["camA", "camB"]  # type: ignore[attr-defined]
    assert sensors[1].offset == pytest.approx(0.1)
    assert world.state(0.1).ids.tolist() == [1]  # camA frame 2; camB frame 1 is empty
    s = world.state(0.2)  # camA frame 3 is empty; camB frame 2 sees person 1
    assert s.ids.tolist() == [1]
    np.testing.assert_allclose(s.xy, [[1.1, 2.0]])
    assert world.state(0.3).ids.tolist() == [2]  # camB frame 3 (camA has ended)
