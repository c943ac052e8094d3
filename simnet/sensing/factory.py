"""Build a scenario's sensors from their ``sensors[i]`` sections."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from simnet.errors import InputError
from simnet.rng import RngFactory, component_rng
from simnet.sensing.appearance import AppearanceModel
from simnet.sensing.base import Sensor
from simnet.sensing.camera import Intrinsics
from simnet.sensing.config import SensorConfig
from simnet.sensing.synthetic import SyntheticSensor
from simnet.world.base import World
from simnet.world.config import DatasetWorldConfig, IdentityAppearanceConfig, WorldConfig

#: Stream name of the identity vectors shared by every camera of a run (never issued by the
#: RngFactory: each sensor derives the same seed from it with ``component_rng``).
IDENTITY_STREAM = "world/appearance"


def identity_seed(seed: int) -> int:
    """Seed of the identity look-up shared by all cameras of a run with ``seed``."""
    return int(component_rng(seed, IDENTITY_STREAM).integers(2**62))


def build_appearance(
    cfg: SensorConfig,
    identities: IdentityAppearanceConfig,
    index: int,
    rngs: RngFactory,
) -> AppearanceModel | None:
    """The appearance model of sensor ``cfg`` (None when disabled)."""
    if not cfg.appearance.enabled:
        return None
    dim = cfg.detector.feature_dim
    for key in ("effective_dim", "identity_dim"):
        value = getattr(identities, key)
        if value is not None and value > dim:
            msg = f"must be at most sensors[{index}].detector.feature_dim ({dim}), got {value}"
            raise InputError(msg, key=f"world.appearance.{key}")
    return AppearanceModel(
        dim=cfg.detector.feature_dim,
        n_facets=identities.n_facets,
        orientation_strength=identities.orientation_strength,
        separability=identities.separability,
        noise=cfg.appearance.noise,
        camera_shift=cfg.appearance.camera_shift,
        rng=rngs(f"sensor/{cfg.id}/appearance"),
        seed=identity_seed(rngs.seed),
        mirror_symmetric=identities.mirror_symmetric,
        drift=identities.drift,
        drift_time=identities.drift_time,
        effective_dim=identities.effective_dim,
        identity_dim=identities.identity_dim,
        lookalike_clusters=identities.lookalike_clusters,
        lookalike_share=identities.lookalike_share,
        occlusion_mix=identities.occlusion_mix,
        lookalike_sway=identities.lookalike_sway,
        jitter=identities.jitter,
        jitter_time=identities.jitter_time,
    )


def build_sensor(
    cfg: SensorConfig,
    index: int,
    world_cfg: WorldConfig,
    world: World,
    rngs: RngFactory,
    base_dir: Path,
) -> Sensor:
    """The sensor of node ``cfg.id``.

    Parameters
    ----------
    cfg : SensorConfig
        The validated ``sensors[index]`` section.
    index : int
        Position of the sensor in ``sensors`` (the appearance model's camera index).
    world_cfg : WorldConfig
        The ``world`` section (identity appearance parameters; dataset or synthetic).
    world : World
        The built world (a dataset world carries the loaded sequences).
    rngs : RngFactory
        Streams ``sensor/<id>/detector``, ``sensor/<id>/keypoints``, ``sensor/<id>/appearance``
        are taken.
    base_dir : Path
        Folder of the scenario file (relative feature files resolve against it).

    Returns
    -------
    Sensor
        A :class:`SyntheticSensor` for synthetic worlds, a replay sensor for datasets.
    """
    appearance = build_appearance(cfg, world_cfg.appearance, index, rngs)
    det_rng = rngs(f"sensor/{cfg.id}/detector")
    kp_rng = rngs(f"sensor/{cfg.id}/keypoints")
    if isinstance(world_cfg, DatasetWorldConfig):
        from simnet.sensing.replay import build_replay_sensor

        return build_replay_sensor(cfg, index, world, appearance, det_rng, kp_rng, Path(base_dir))
    cam = cfg.camera
    intr = Intrinsics.from_fov(cam.width, cam.height, float(np.radians(cam.hfov)))
    return SyntheticSensor(
        sensor_id=cfg.id,
        intr=intr,
        fps=cam.fps,
        offset=cam.offset,
        min_height=cam.min_height,
        detector=cfg.detector.params(),
        keypoints=cfg.keypoints.params() if cfg.keypoints.enabled else None,
        appearance=appearance,
        camera_index=index,
        rng=det_rng,
        kp_rng=kp_rng,
        grid=cam.occlusion_grid,
        min_visibility=cam.truth_min_visibility,
    )
