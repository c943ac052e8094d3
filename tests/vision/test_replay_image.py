"""Replays with real appearance: ``sensors[i].appearance: {kind: image}`` on PETS09-S2L1."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pydantic import TypeAdapter

from simnet.rng import RngFactory
from simnet.sensing.config import SensorConfig
from simnet.sensing.factory import build_sensor
from simnet.sensing.replay import ReplaySensor, iter_frames
from simnet.world.config import WorldConfig
from simnet.world.factory import build_world

PETS = {"kind": "dataset", "format": "mot", "sequence": "mot15/PETS09-S2L1"}
SLICE = (101, 120)  # 20 frames


def _sensor(data_root: Path, appearance: dict, source: dict | None = None) -> ReplaySensor:
    wc = TypeAdapter(WorldConfig).validate_python({**PETS, "root": str(data_root)})
    rngs = RngFactory(0)
    world = build_world(wc, rngs, Path("."))
    src = source or {"detections": "det", "frames": list(SLICE)}
    cfg = SensorConfig.model_validate({"id": "cam", "source": src, "appearance": appearance})
    sensor = build_sensor(cfg, 0, wc, world, rngs, data_root)
    assert isinstance(sensor, ReplaySensor)
    return sensor


def test_image_replay_gives_the_real_crops_features(
    data_root: Path, tmp_path: Path, cv2_mod
) -> None:
    from simnet.vision.boxes import sequence_boxes
    from simnet.vision.embedders.color_hist import ColorHistEmbedder
    from simnet.vision.frames import open_frames

    looks = {"kind": "image", "embedder": "colour_hist", "pose": False, "cache": str(tmp_path)}
    sensor = _sensor(data_root, looks)
    cached = list(tmp_path.glob("PETS09-S2L1/det-color-hist-*.npy"))
    assert len(cached) == 1  # computed once for the slice's rows
    # the same crops embedded independently, straight from the video
    folder = data_root / "mot15" / "PETS09-S2L1"
    rows = sequence_boxes(folder, "det")
    embedder = ColorHistEmbedder(input_size=(64, 128))
    frames = open_frames(folder)
    expected: dict[int, np.ndarray] = {}
    try:
        for k, image in frames.iter_frames(np.arange(SLICE[0], SLICE[1] + 1)):
            m = np.flatnonzero(rows.frame == k)
            expected[k] = embedder.embed_boxes(image, rows.boxes[m])
    finally:
        frames.close()
    n_det = n_clutter = 0
    for k, obs in iter_frames(sensor):
        feats = obs.detections.features
        want = expected[SLICE[0] + k - 1]
        assert feats is not None and feats.shape == want.shape  # det.txt order, every row
        np.testing.assert_allclose(feats, want, atol=1e-6)
        n_det += len(feats)
        n_clutter += int((obs.det_person < 0).sum())
    assert n_det > 80 and n_clutter > 0  # false positives got their own crop's feature
    # a second sensor reuses the cache (same file, same values)
    again = _sensor(data_root, looks)
    assert list(tmp_path.glob("PETS09-S2L1/det-color-hist-*.npy")) == cached
    np.testing.assert_array_equal(again.features, sensor.features)


def test_image_replay_needs_recorded_detections(data_root: Path, tmp_path: Path, cv2_mod) -> None:
    from simnet.errors import InputError

    looks = {"kind": "image", "pose": False, "cache": str(tmp_path)}
    with pytest.raises(InputError, match=r"sensors\[0\]\.appearance.*recorded detections"):
        _sensor(data_root, looks, {"detections": "gt", "frames": list(SLICE)})


def test_cnn_without_weights_is_a_schema_error() -> None:
    from pydantic import ValidationError

    with pytest.raises(ValidationError, match="needs weights"):
        SensorConfig.model_validate({"id": "c", "appearance": {"kind": "image", "embedder": "cnn"}})


def test_image_replay_keypoints_come_from_blazepose(
    data_root: Path, tmp_path: Path, mediapipe_mod
) -> None:
    from simnet.vision.pose import PoseEstimator
    from simnet.vision.sequence_cache import sequence_keypoints

    looks = {"kind": "image", "cache": str(tmp_path)}
    sensor = _sensor(data_root, looks, {"detections": "det", "frames": [101, 102]})
    rows = np.unique(sensor.seq.det.source_row)
    folder = data_root / "mot15" / "PETS09-S2L1"
    kps = sequence_keypoints(folder, "det", PoseEstimator(), tmp_path, rows=rows)  # the cache
    seen = 0
    for _, obs in iter_frames(sensor):
        got = obs.detections.keypoints
        assert got is not None
        d = sensor.seq.det.at(_)
        np.testing.assert_array_equal(got, kps[sensor.seq.det.source_row[d]])
        seen += len(got)
    assert seen > 5 and (kps[rows, :, 2] > 0).any()  # BlazePose found shoulders and hips


def test_cache_file_names_follow_every_input(data_root: Path, tmp_path: Path, cv2_mod) -> None:
    from simnet.vision.embedders.color_hist import ColorHistEmbedder
    from simnet.vision.pose import PoseEstimator
    from simnet.vision.sequence_cache import feature_path, pose_path

    folder = data_root / "mot15" / "TUD-Campus"
    a = ColorHistEmbedder(input_size=(64, 128))
    path = feature_path(folder, "det", a, tmp_path)
    assert path == feature_path(folder, "det", ColorHistEmbedder(input_size=(64, 128)), tmp_path)
    assert path != feature_path(folder, "det", ColorHistEmbedder(stripes=4), tmp_path)
    assert path != feature_path(folder, "gt", a, tmp_path)
    assert path != feature_path(folder, "det", a, tmp_path, rows=np.arange(10))
    assert pose_path(folder, "det", PoseEstimator(), tmp_path) != pose_path(
        folder, "det", PoseEstimator(margin=0.3), tmp_path
    )
