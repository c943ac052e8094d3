"""Calibrated parameter sets of the synthetic appearance and keypoint models (the presets).

:data:`CALIBRATED_PETS_CNN` is fitted (:func:`analysis.appearance_fit.fit_appearance`, moment
matching; nothing tuned by hand, nothing tuned to a rank-1) to the features that the
project's CNN embedder, trained on TUD-Campus and TUD-Stadtmitte only, gives the 4650
ground-truth crops of PETS09-S2L1 (19 people, 7 fps), with S2T ratios from BlazePose
keypoints as the orientation coordinate. Reproduce it (and its validation against the real
crops' re-ID rank-1) with::

    python -m simnet.vision.calibrate --work runs/calibrate

It is one camera's fit, so it has no camera shift (the camera's colour is part of the
mean); multi-camera scenarios add their own ``camera_shift``. ``noise`` is a per-sensor
setting in scenarios (``sensors[i].appearance.noise``), the rest belong to
``world.appearance``.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

CALIBRATED_PETS_CNN: dict[str, Any] = {
    "separability": 1.13,
    "orientation_strength": 0.587,
    "drift": 1.12,
    "drift_time": 4.68,
    "noise": 0.903,
    "effective_dim": 13.9,
    "identity_dim": 6.29,
    "n_facets": 8,
    "mirror_symmetric": True,
    "camera_shift": 0.0,
}
"""``AppearanceModel`` keyword parameters fitted to the TUD-trained CNN on PETS09-S2L1."""

POSE_BLAZEPOSE_PETS: dict[str, Any] = {
    "flip_front": 0.05,
    "flip_back": 0.272,
    "pose_dropout": 0.033,
    "lateral_noise": 0.02,
    "width_scale": 0.7,
    "hide_covered": True,
}
"""Pose-estimator errors of the keypoint model fitted to BlazePose on the uncovered real
PETS09-S2L1 crops (:func:`simnet.sensing.keypoints_fit.fit_pose_errors`: S2T defined on
92.6 %, sign agreement with the motion-derived facing 82.0 % real, 82.2 % synthetic; front
views 91.5 / 92.8 %, back views 74.3 / 74.1 %), plus hidden keypoints of covered parts."""

CALIBRATED_PETS_COLOUR_HIST: dict[str, Any] = {
    "separability": 0.41,
    "orientation_strength": 0.158,
    "drift": 0.4,
    "drift_time": 5.41,
    "noise": 0.229,
    "effective_dim": 24.1,
    "identity_dim": 7.76,
    "n_facets": 8,
    "mirror_symmetric": True,
    "camera_shift": 0.0,
    "lookalike_clusters": 8,
    "lookalike_share": 0.995,
    "lookalike_sway": 21.6,
    "occlusion_mix": 1.33,
}
"""Every term of ``AppearanceModel`` fitted to the colour-histogram embedder (6 stripes, HSV
16/8/8, 64x128 crops: 192 dimensions) on the real PETS09-S2L1 crops
(:mod:`simnet.vision.calibrate_extended`): the moment-matched base on the uncovered crops,
the look-alike share to the median nearest-other-identity ratio (0.468 real, 0.53
synthetic: the share sits at the top of its range), the look-alike sway to the share of
within-identity variance along the direction to the nearest other identity (0.109 real and
synthetic) and the occlusion mix to the fall of mean-gallery rank-1 from uncovered to more
than half covered queries (68.8 points real, 67.2 synthetic)."""

LOOKALIKE_KEYS = ("lookalike_clusters", "lookalike_share", "lookalike_sway", "occlusion_mix")

PRESET_PETS_CNN: dict[str, Any] = {
    **CALIBRATED_PETS_CNN,
    "lookalike_clusters": 8,
    "lookalike_share": 0.995,
    "lookalike_sway": 24.7,
    "occlusion_mix": 0.875,
}
"""The ``pets-cnn`` preset: :data:`CALIBRATED_PETS_CNN` with look-alikes, occlusion mixing
and the BlazePose pose errors, fitted (:func:`simnet.vision.calibrate_extended.fit_extended`
with published targets, on the real PETS09-S2L1 crops' boxes, headings, times, covered
fractions and occluders) to statistics of the CNN's features, which were not at hand for
this fit: the median nearest-other ratio 0.15 (not reached: 0.59 at the top of the share's
range), the CNN's fall of mean-gallery rank-1 from 68.8 % over all queries to 41 % on
queries more than half covered (27.8 points; 30.8 synthetic), and, for the sway, the
variation alignment measured on the same people with the colour-histogram embedder (0.109;
0.111 synthetic) — an assumption that it belongs to the people, not the embedder. Rank-1
on PETS09-S2L1 against the CNN's real crops: full +5.1, mean -3.6, orientation-8 +10.3
points (docs/results.md)."""

WORLD_KEYS = (
    "separability",
    "orientation_strength",
    "drift",
    "drift_time",
    "effective_dim",
    "identity_dim",
    "n_facets",
    "mirror_symmetric",
)
"""The keys that go in a scenario's ``world.appearance`` (the others are per sensor)."""

NO_JITTER = {"jitter": 0.0, "jitter_time": 0.5}
"""The fast look drift of a fit with two time scales: none in the presets, which were fitted
with one (the drift; docs/results.md compares the two fits)."""

PRESET_WORLD_KEYS = WORLD_KEYS + LOOKALIKE_KEYS + tuple(NO_JITTER)
"""The ``world.appearance`` keys a preset sets."""

SENSOR_KEYS = ("noise",)
"""Keys a preset sets in ``sensors[i].appearance`` (where the scenario does not set them).

``camera_shift`` is not among them: a one-camera fit cannot measure how cameras differ, so
every sensor keeps its own (multi-camera scenarios choose it; the paper's one-camera
replays set 0)."""

KEYPOINT_KEYS = tuple(POSE_BLAZEPOSE_PETS)
"""Keys a preset sets in ``sensors[i].keypoints`` (where the scenario does not set them)."""

PRESETS: dict[str, dict[str, Any]] = {
    "pets-cnn": {**PRESET_PETS_CNN, **NO_JITTER, **POSE_BLAZEPOSE_PETS},
    "colour-hist": {**CALIBRATED_PETS_COLOUR_HIST, **NO_JITTER, **POSE_BLAZEPOSE_PETS},
}
"""Calibrated sets by the name a scenario gives them (``world.appearance.preset``):
appearance terms, the per-sensor noise and the keypoint model's pose-estimator errors."""


def apply_sensor_preset(preset: str | None, sensors: Sequence[Any]) -> None:
    """Set each sensor's :data:`SENSOR_KEYS` (``appearance``) and :data:`KEYPOINT_KEYS`
    (``keypoints``) to the preset's values.

    Only keys the scenario did not give are set (pydantic's ``model_fields_set``), so a
    sensor can still override the preset; nothing happens without a preset.

    Parameters
    ----------
    preset : str or None
        A key of :data:`PRESETS`.
    sensors : sequence of simnet.sensing.config.SensorConfig
        Changed in place.
    """
    if preset is None:
        return
    values = PRESETS[preset]
    for sensor in sensors:
        for section, keys in ((sensor.appearance, SENSOR_KEYS), (sensor.keypoints, KEYPOINT_KEYS)):
            for key in keys:
                if key in values and key not in section.model_fields_set:
                    setattr(section, key, values[key])
                    section.model_fields_set.discard(key)
