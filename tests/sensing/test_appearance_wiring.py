"""The drift and spectrum parameters from the scenario to the replayed features."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from simnet.errors import InputError
from simnet.rng import RngFactory
from simnet.sensing.calibrated import CALIBRATED_PETS_CNN, WORLD_KEYS
from simnet.sensing.config import SensorConfig
from simnet.sensing.factory import build_appearance
from simnet.sensing.replay import iter_frames, replay_sequence
from simnet.world.config import IdentityAppearanceConfig


def test_world_appearance_reaches_the_model() -> None:
    looks = IdentityAppearanceConfig(drift=0.7, drift_time=2.5, effective_dim=12, identity_dim=5)
    model = build_appearance(SensorConfig(id="cam"), looks, 0, RngFactory(3))
    assert model is not None
    assert (model.drift, model.drift_time) == (0.7, 2.5)
    assert (model.effective_dim, model.identity_dim) == (12.0, 5.0)
    default = build_appearance(SensorConfig(id="cam"), IdentityAppearanceConfig(), 0, RngFactory(3))
    assert default is not None and default.drift == 0.0 and default.effective_dim is None


def test_effective_dim_beyond_the_feature_dim_is_a_clear_error() -> None:
    cfg = SensorConfig.model_validate({"id": "cam", "detector": {"feature_dim": 16}})
    looks = IdentityAppearanceConfig(identity_dim=20)
    with pytest.raises(InputError, match=r"world\.appearance\.identity_dim.*feature_dim \(16\)"):
        build_appearance(cfg, looks, 0, RngFactory(0))


def test_calibrated_set_fits_the_schema() -> None:
    IdentityAppearanceConfig(**{k: CALIBRATED_PETS_CNN[k] for k in WORLD_KEYS})


def _person_features(folder: Path, appearance: dict[str, object], person: int) -> np.ndarray:
    sensor = replay_sequence(folder, seed=2, detections="gt", appearance=appearance)
    out = []
    for _, obs in iter_frames(sensor):
        pick = obs.det_person == person
        if pick.any():
            out.append(obs.detections.features[pick][0])
    return np.asarray(out)


def test_replay_passes_the_frame_time_to_the_drift(mot15: Path) -> None:
    still = {"noise": 0.0, "orientation_strength": 0.0, "camera_shift": 0.0}
    folder = mot15 / "TUD-Campus"
    flat = _person_features(folder, still, person=1)
    assert len(flat) > 20
    np.testing.assert_allclose(flat - flat[0], 0.0, atol=1e-6)  # no drift: one look throughout
    moving = _person_features(folder, {**still, "drift": 1.0, "drift_time": 0.5}, person=1)
    assert len(moving) == len(flat)
    step = np.linalg.norm(np.diff(moving, axis=0), axis=1)
    assert (step > 1e-3).all()  # the look changes from frame to frame ...
    # ... and more over 10 views (about 0.4 s: correlation 0.45) than over one (0.04 s: 0.92)
    assert np.linalg.norm(moving[10:] - moving[:-10], axis=1).mean() > 1.5 * step.mean()


@pytest.mark.parametrize("name", ["pets09", "adl_rundle8", "venice2"])
def test_paper_single_scenarios_use_the_calibrated_set(name: str) -> None:
    from simnet.scenario import load_scenario

    repo = Path(__file__).resolve().parents[2]
    sc = load_scenario(repo / "scenarios" / f"paper_single_{name}.yaml").scenario
    looks = sc.world.appearance.model_dump()
    assert {k: looks[k] for k in WORLD_KEYS} == {k: CALIBRATED_PETS_CNN[k] for k in WORLD_KEYS}
    cam = sc.sensors[0].appearance
    assert (cam.noise, cam.camera_shift) == (
        CALIBRATED_PETS_CNN["noise"],
        CALIBRATED_PETS_CNN["camera_shift"],
    )


def test_synthetic_worlds_pass_frame_times_to_the_drift(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from simnet.runner import execute
    from simnet.scenario import load_scenario
    from simnet.sensing.appearance import AppearanceModel

    seen: list[float] = []
    original = AppearanceModel.features

    def spy(self, person_ids, view_angle, camera_index=0, time=None, **cover):
        seen.append(float(np.max(time)))
        return original(self, person_ids, view_angle, camera_index, time=time, **cover)

    monkeypatch.setattr(AppearanceModel, "features", spy)
    repo = Path(__file__).resolve().parents[2]
    sets = ["duration=1", "world.appearance.drift=0.5", "world.appearance.drift_time=2"]
    execute(load_scenario(repo / "scenarios" / "quickstart.yaml", sets), tmp_path / "run")
    assert seen and min(seen) >= 0.0 and max(seen) > 0.5  # frame times (s), not None
