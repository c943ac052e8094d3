"""A sensor replaying a recorded camera (or a virtual camera cut from one).

Per frame the sensor reports, from the (virtual) camera's tables:

- **truth**: the ground truth boxes of the frame (clipped to the image), their visibility
  (recorded, or estimated from box overlap) and world positions (NaN where unknown);
- **detections**, by ``source.detections``:

  - ``det``: the recorded detections (file order; optionally those scoring at least
    ``min_score``). The identity behind each one comes from one-to-one IoU matching to the
    frame's ground truth as reported (clipped to the image, as the run is evaluated;
    IoU >= ``iou_threshold``, Hungarian); unmatched ones are clutter;
  - ``gt``: the ground-truth boxes passed through the detector model (misses by visibility
    and size, box noise, Poisson clutter, scores; shuffled);

- **features**: precomputed per-detection features (``source.features``, rows of
  ``det.txt``; rows without one fall back to the model) or the appearance model, fed with
  the matched identity, its heading relative to the camera and the frame time (the clock of
  the appearance drift);
- **keypoints**: synthesised in each detection box from the same relative heading.

The relative heading comes from the motion estimate of the matched ground truth; people never
seen moving get a fixed per-identity angle. Unmatched recorded detections (false positives)
look alike when they recur at the same place and size: their appearance identity is the
image cell of the box (:func:`clutter_identity`), as a static false-positive object would.
The platform pose passed to :meth:`observe` is ignored: the recorded camera is where it was.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from simnet.datasets.assign import match_to_truth
from simnet.datasets.derive import annotate
from simnet.datasets.features import load_features
from simnet.datasets.mot import load_mot_sequence
from simnet.datasets.root import resolve
from simnet.datasets.tables import Sequence
from simnet.datasets.virtual import split_regions, virtual_camera
from simnet.errors import InputError
from simnet.platform import Pose
from simnet.rng import component_rng
from simnet.sensing.appearance import AppearanceModel
from simnet.sensing.base import Observation, Sensor
from simnet.sensing.camera import clip_boxes
from simnet.sensing.config import SensorConfig
from simnet.sensing.detector import DetectorParams, run_detector
from simnet.sensing.keypoints import KeypointParams, synth_keypoints
from simnet.sensing.occlusion_mix import detection_cover, hide_covered_keypoints
from simnet.world.base import World, WorldState
from simnet.world.replay import DatasetWorld
from trackers.types import Detections

_GOLDEN = 0.6180339887498949


def fallback_heading(ids: np.ndarray) -> np.ndarray:
    """A fixed angle (rad) per identity for people whose heading is unknown."""
    return 2 * np.pi * np.mod(np.asarray(ids, dtype=np.float64) * _GOLDEN, 1.0) - np.pi


CLUTTER_ID_BASE = 1 << 40
CLUTTER_CELL = 32.0  # px


def clutter_identity(boxes: np.ndarray) -> np.ndarray:
    """Appearance identity ``(n,)`` int64 of false positives: the cell of their box.

    The cell is the box centre on a ``CLUTTER_CELL`` px grid and the box height on a
    quarter-octave scale; identities start at ``CLUTTER_ID_BASE`` (never a person id).
    """
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    cx = np.floor((b[:, 0] + 0.5 * b[:, 2]) / CLUTTER_CELL).astype(np.int64)
    cy = np.floor((b[:, 1] + 0.5 * b[:, 3]) / CLUTTER_CELL).astype(np.int64)
    cs = np.floor(4 * np.log2(np.maximum(b[:, 3], 1.0))).astype(np.int64)
    return CLUTTER_ID_BASE + (cx & 0xFFF) * (1 << 20) + (cy & 0xFFF) * (1 << 8) + (cs & 0xFF)


class ReplaySensor(Sensor):
    """Replays one (virtual) recorded camera; see the module docstring.

    Parameters
    ----------
    sensor_id : str
    seq : Sequence
        The (virtual) camera, ground truth annotated with visibility and headings.
    mode : {"det", "gt"}
        Recorded detections, or detections derived from ground truth.
    detector : DetectorParams
        Detector model (mode ``gt``).
    keypoints : KeypointParams or None
    appearance : AppearanceModel or None
    camera_index : int
    rng, kp_rng : numpy.random.Generator
        Detector and keypoint streams.
    min_score : float, optional
        Recorded detections scoring below are dropped.
    iou_threshold : float
        Detection-to-truth matching threshold.
    features : ndarray, shape (n_det_rows, D), optional
        Precomputed features by detection-file row (NaN rows: use the model).
    real_keypoints : ndarray, shape (n_det_rows, 4, 3), optional
        Keypoints by detection-file row in this camera's image coordinates (a real pose
        estimator's); used instead of synthetic ones for recorded detections.
    """

    def __init__(
        self,
        sensor_id: str,
        seq: Sequence,
        mode: str,
        detector: DetectorParams,
        keypoints: KeypointParams | None,
        appearance: AppearanceModel | None,
        camera_index: int,
        rng: np.random.Generator,
        kp_rng: np.random.Generator,
        min_score: float | None = None,
        iou_threshold: float = 0.5,
        features: np.ndarray | None = None,
        real_keypoints: np.ndarray | None = None,
    ) -> None:
        if mode == "det" and seq.det is None:
            raise InputError(f"camera {seq.name!r} has no detections; use detections: gt")
        self.sensor_id = sensor_id
        self.seq = seq
        self.fps = seq.fps
        self.offset = seq.time_offset
        self.n_frames = seq.n_frames
        self.mode = mode
        self.detector = detector
        self.keypoints = keypoints
        self.appearance = appearance
        self.camera_index = int(camera_index)
        self.rng = rng
        self.kp_rng = kp_rng
        self.min_score = min_score
        self.iou_threshold = float(iou_threshold)
        self.features = features
        self.real_keypoints = real_keypoints

    @property
    def image_size(self) -> tuple[int, int]:
        return (self.seq.width, self.seq.height)

    def observe(self, frame: int, t: float, pose: Pose, world: WorldState) -> Observation:
        """Frame ``frame`` of the recording at simulated time ``t`` (s; the appearance drift's
        clock); ``pose`` and ``world`` are not used."""
        gt = self.seq.gt
        g = gt.at(frame)
        truth_boxes = clip_boxes(gt.boxes[g], *self.image_size)
        vis = np.nan_to_num(gt.visibility[g], nan=1.0)
        ids = gt.ids[g]
        rel_truth = gt.rel_heading[g]
        rel_truth = np.where(np.isnan(rel_truth), fallback_heading(ids), rel_truth)
        if self.mode == "det":
            boxes, scores, match, rows = self._recorded(frame, truth_boxes)
        else:
            out = run_detector(truth_boxes, vis, self.detector, self.image_size, self.rng)
            order = self.rng.permutation(len(out.scores))
            boxes, scores, match = out.boxes[order], out.scores[order], out.source[order]
            rows = None
        true = match >= 0
        person = np.where(true, ids[np.maximum(match, 0)] if len(ids) else -1, -1)
        rel = self.rng.uniform(-np.pi, np.pi, len(match))
        rel[true] = rel_truth[match[true]]
        det_vis = self.kp_rng.uniform(0.3, 1.0, len(match))
        det_vis[true] = vis[match[true]]
        look = person.copy()
        if self.mode == "det":
            look[~true] = clutter_identity(boxes[~true])
        depth = -(truth_boxes[:, 1] + truth_boxes[:, 3])  # lower in the image = nearer
        cover: tuple[np.ndarray | None, np.ndarray | None] = (None, None)
        if self.appearance is not None and self.appearance.occlusion_mix > 0:
            cover = detection_cover(match, vis, truth_boxes, depth, ids)
        feats = self._features(look, rel, rows, t, cover)
        kps = None
        if self.real_keypoints is not None and rows is not None:
            kps = self.real_keypoints[rows]
        elif self.keypoints is not None:
            kps = synth_keypoints(boxes, rel, det_vis, self.kp_rng, self.keypoints)
            if self.keypoints.hide_covered:
                kps = hide_covered_keypoints(kps, match, truth_boxes, depth)
        return Observation(
            detections=Detections(boxes, scores, feats, kps),
            det_person=person.astype(np.int64),
            truth_ids=ids.copy(),
            truth_boxes=truth_boxes,
            truth_visibility=vis,
            truth_xy=gt.xy[g].copy(),
        )

    def _recorded(
        self, frame: int, truth_boxes: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        det = self.seq.det
        assert det is not None
        d = det.at(frame)
        boxes, scores, rows = det.boxes[d], det.score[d], det.source_row[d]
        if self.min_score is not None:
            keep = scores >= self.min_score
            boxes, scores, rows = boxes[keep], scores[keep], rows[keep]
        match = match_to_truth(boxes, truth_boxes, self.iou_threshold)
        return boxes, scores, match, rows

    def _features(
        self,
        person: np.ndarray,
        rel: np.ndarray,
        rows: np.ndarray | None,
        t: float,
        cover: tuple[np.ndarray | None, np.ndarray | None] = (None, None),
    ) -> np.ndarray | None:
        model = None
        if self.appearance is not None:
            covered, occluder = cover
            model = self.appearance.features(
                person, rel, self.camera_index, time=t, covered=covered, occluder=occluder
            )
        if self.features is None or rows is None:
            return model
        pre = self.features[rows]
        missing = np.isnan(pre).any(axis=1)
        if missing.any():
            if model is None or model.shape[1] != pre.shape[1]:
                raise InputError("precomputed features missing for some detections")
            pre[missing] = model[missing]
        return pre


def source_sequence(cfg: SensorConfig, index: int, world: World) -> tuple[Sequence, Sequence]:
    """The recorded camera of sensor ``cfg`` (``sensors[index]``) and the virtual camera it
    replays."""
    if not isinstance(world, DatasetWorld):
        raise InputError("replay sensors need a dataset world", key="world.kind")
    src = cfg.source
    seq = world.camera(src.camera, key=f"sensors[{index}].source.camera")
    region, regions = src.region, None
    if src.split is not None:
        sp = src.split
        regions = split_regions(seq.width, seq.height, sp.count, sp.overlap, sp.axis)
        region = regions[sp.index]
    if src.frames is not None and src.frames[0] > seq.n_frames:
        msg = f"first frame {src.frames[0]} beyond the {seq.n_frames} frames of {seq.name!r}"
        raise InputError(msg, key=f"sensors[{index}].source.frames")
    view = virtual_camera(seq, cfg.id, region, regions, src.frames, src.min_inside)
    return seq, view


def build_replay_sensor(
    cfg: SensorConfig,
    index: int,
    world: World,
    appearance: AppearanceModel | None,
    rng: np.random.Generator,
    kp_rng: np.random.Generator,
    base_dir: Path,
) -> ReplaySensor:
    """The replay sensor of ``cfg`` (``sensors[index]``) in a dataset world.

    A relative ``source.features`` path is looked up under the data root first, then under
    the scenario's folder ``base_dir``.
    """
    seq, view = source_sequence(cfg, index, world)
    feats, real_kps = None, None
    if cfg.appearance.enabled and cfg.appearance.kind == "image":
        feats, real_kps = image_features(cfg, index, seq, view, Path(base_dir))
    elif cfg.source.features is not None:
        key = f"sensors[{index}].source.features"
        if seq.det is None:
            raise InputError("features need recorded detections", key=key)
        assert isinstance(world, DatasetWorld)
        root = world.root if (world.root / cfg.source.features).exists() else Path(base_dir)
        feats = load_features(resolve(root, cfg.source.features, key=key), len(seq.det))
    return ReplaySensor(
        sensor_id=cfg.id,
        seq=view,
        mode=cfg.source.detections,
        detector=cfg.detector.params(),
        keypoints=cfg.keypoints.params() if cfg.keypoints.enabled else None,
        appearance=appearance,
        camera_index=index,
        rng=rng,
        kp_rng=kp_rng,
        min_score=cfg.source.min_score,
        iou_threshold=cfg.source.iou_threshold,
        features=feats,
        real_keypoints=real_kps,
    )


def image_features(
    cfg: SensorConfig, index: int, seq: Sequence, view: Sequence, base_dir: Path
) -> tuple[np.ndarray, np.ndarray | None]:
    """Real crops' features and keypoints by det.txt row (``appearance: {kind: image}``).

    Keypoints are shifted into the virtual camera's image coordinates.
    """
    from simnet.vision.replay_features import build_image_embedder, image_appearance
    from simnet.vision.sequence_cache import default_cache

    key = f"sensors[{index}].appearance"
    app = cfg.appearance
    if cfg.source.detections != "det" or seq.det is None or view.det is None:
        raise InputError("kind: image needs recorded detections (source.detections: det)", key=key)
    if cfg.source.features is not None:
        raise InputError("give source.features or appearance kind image, not both", key=key)
    embedder = build_image_embedder(app.embedder, app.weights, base_dir, f"{key}.embedder")
    rows: np.ndarray | None = np.unique(view.det.source_row)
    if rows is not None and len(rows) == len(seq.det):
        rows = None  # the whole sequence: the cache of every row
    cache = default_cache() if app.cache is None else Path(app.cache).expanduser()
    if not cache.is_absolute():
        cache = base_dir / cache
    try:
        feats, kps = image_appearance(Path(seq.path), rows, embedder, app.pose, cache)
    except FileNotFoundError as exc:
        raise InputError(f"no video or images for {seq.name!r}: {exc}", key=key) from None
    if kps is not None:
        x0, y0 = _region_origin(cfg, seq)
        found = kps[:, :, 2] > 0
        kps[:, :, 0] = np.where(found, kps[:, :, 0] - x0, 0.0)
        kps[:, :, 1] = np.where(found, kps[:, :, 1] - y0, 0.0)
    return feats, kps


def _region_origin(cfg: SensorConfig, seq: Sequence) -> tuple[float, float]:
    """Top-left corner (px) of the virtual camera's region in the recorded image."""
    src = cfg.source
    if src.split is not None:
        sp = src.split
        region = split_regions(seq.width, seq.height, sp.count, sp.overlap, sp.axis)[sp.index]
        return float(region[0]), float(region[1])
    if src.region is not None:
        return float(src.region[0]), float(src.region[1])
    return 0.0, 0.0


def replay_sequence(
    folder: str | Path,
    *,
    seed: int = 0,
    detections: str = "det",
    appearance: Mapping[str, Any] | None = None,
    keypoints: bool = True,
    min_score: float | None = None,
    flavour: str = "auto",
    assumed_hfov: float = 60.0,
    camera_index: int = 0,
) -> ReplaySensor:
    """A replay sensor for one MOTChallenge folder, outside any scenario (tests, studies).

    Parameters
    ----------
    folder : str or Path
        A MOTChallenge sequence folder.
    seed : int
        Seeds the identity looks (shared by every sensor built with the same seed), the
        detector and the keypoint noise.
    detections : {"det", "gt"}
        Replay ``det.txt`` or derive detections from ground truth (default detector model).
    appearance : dict, optional
        :class:`AppearanceModel` keyword parameters (``dim``, ``n_facets``,
        ``orientation_strength``, ``separability``, ``noise``, ``camera_shift``,
        ``mirror_symmetric``, ``drift``, ``drift_time``, ``effective_dim``,
        ``identity_dim``); None uses the defaults.
        :data:`simnet.sensing.calibrated.CALIBRATED_PETS_CNN` is a calibrated set.
    keypoints : bool
        Synthesise keypoints (default :class:`KeypointParams`).
    min_score : float, optional
        Drop replayed detections scoring below.
    flavour : str
        MOTChallenge flavour (``auto``, ``mot15``, ``mot16``, ``mot17``).
    assumed_hfov : float
        Field of view (deg) assumed by the image-plane heading estimate.
    camera_index : int
        The appearance model's camera index.

    Examples
    --------
    >>> sensor = replay_sequence(root / "mot15" / "PETS09-S2L1", seed=1)  # doctest: +SKIP
    >>> for frame, obs in iter_frames(sensor):  # doctest: +SKIP
    ...     tracker.step(obs.detections, 1 / sensor.fps)
    """
    from simnet.sensing.factory import identity_seed  # the factory imports this module

    seq = load_mot_sequence(folder, flavour)  # type: ignore[arg-type]
    seq = annotate(seq, float(np.radians(assumed_hfov)))
    model = AppearanceModel(
        **(appearance or {}),
        rng=component_rng(seed, f"replay/{seq.name}/appearance"),
        seed=identity_seed(seed),
    )
    return ReplaySensor(
        sensor_id=seq.name,
        seq=seq,
        mode=detections,
        detector=DetectorParams(),
        keypoints=KeypointParams() if keypoints else None,
        appearance=model,
        camera_index=camera_index,
        rng=component_rng(seed, f"replay/{seq.name}/detector"),
        kp_rng=component_rng(seed, f"replay/{seq.name}/keypoints"),
        min_score=min_score,
    )


def iter_frames(sensor: ReplaySensor) -> Iterator[tuple[int, Observation]]:
    """``(frame, observation)`` for every frame 1..n_frames of a replay sensor."""
    empty = WorldState.empty(0.0)
    for k in range(1, sensor.seq.n_frames + 1):
        yield k, sensor.observe(k, float(sensor.seq.frame_time(k)), Pose(0.0, 0.0, 0.0), empty)
