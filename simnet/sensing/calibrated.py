"""Calibrated parameter sets of the synthetic appearance model.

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

SENSOR_KEYS = ("noise",)
"""Keys a preset sets in ``sensors[i].appearance`` (where the scenario does not set them).

``camera_shift`` is not among them: a one-camera fit cannot measure how cameras differ, so
every sensor keeps its own (multi-camera scenarios choose it; the paper's one-camera
replays set 0)."""

PRESETS: dict[str, dict[str, Any]] = {"pets-cnn": CALIBRATED_PETS_CNN}
"""Calibrated sets by the name a scenario gives them (``world.appearance.preset``)."""


def apply_sensor_preset(preset: str | None, sensors: Sequence[Any]) -> None:
    """Set the :data:`SENSOR_KEYS` of each sensor's ``appearance`` to the preset's values.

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
        section = sensor.appearance
        for key in SENSOR_KEYS:
            if key in values and key not in section.model_fields_set:
                setattr(section, key, values[key])
                section.model_fields_set.discard(key)
