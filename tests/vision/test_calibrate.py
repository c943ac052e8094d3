"""The calibration command: its pipeline on a small subset (fast) and in full (slow)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from simnet.vision.calibrate import (
    bank_features,
    model_parameters,
    rank1_validation,
    report,
)


def test_calibration_pipeline_on_the_first_frames(mot15_dir: Path, cv2_mod) -> None:
    """Colour histograms of the first 80 frames of PETS09-S2L1, motion orientation."""
    from analysis.appearance_fit import fit_appearance
    from simnet.vision.embedders.color_hist import ColorHistEmbedder
    from simnet.vision.training.bank import collect_crops

    folder = mot15_dir / "PETS09-S2L1"
    bank = collect_crops([folder], (32, 64))
    bank = bank.select(bank.frame <= 80, relabel=False)
    real = bank_features(folder, bank, ColorHistEmbedder(input_size=(32, 64)), None)
    assert len(real.features) == len(bank) and np.isnan(real.s2t).all()
    np.testing.assert_allclose(real.times, (bank.frame - 1) / 7.0)
    u = real.orientation("motion")
    assert np.isfinite(u).mean() > 0.9 and np.nanmin(u) >= 0 and np.nanmax(u) <= 1
    fit = fit_appearance(real.features, real.ids, real.times, u)
    params = model_parameters(fit, real.features.shape[1])
    assert params["dim"] == real.features.shape[1] and params["n_facets"] == 8
    for key in ("separability", "orientation_strength", "drift", "noise", "drift_time"):
        assert np.isfinite(params[key]) and params[key] >= 0, key
    # the fitted lag profile follows the observed one at short lags (where pairs abound)
    lp = fit.lag_profile
    np.testing.assert_allclose(lp["fitted"][:6], lp["observed"][:6], rtol=0.25)
    # validation on the same 80 frames: the real table without S2T has no orientation rows
    table = rank1_validation(real, params, [0], max_frames=80)
    assert list(table["representation"]) == ["full", "mean", "random-2"]
    assert table[["real_mean", "synthetic_mean"]].stack().between(0, 100).all()
    assert (table["real_std"] == 0).all()  # one seed
    text = report(fit, params, table)
    assert "separability" in text and "random-2" in text


@pytest.mark.slow
def test_calibrate_command(mot15_dir: Path, tmp_path: Path, torch_mod) -> None:
    """The whole command, training a short CNN, motion orientation (a few minutes)."""
    from simnet.vision.calibrate import _main

    args = ["--work", str(tmp_path), "--steps", "60", "--seeds", "1", "--orientation", "motion"]
    code = _main(args)
    assert code == 0
    out = json.loads((tmp_path / "calibration.json").read_text())
    assert out["n_crops"] == 4650 and out["parameters"]["dim"] == 128
    reps = [r["representation"] for r in out["validation"]]
    assert reps[:3] == ["full", "mean", "random-2"]
