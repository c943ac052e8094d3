"""The re-ID study: gallery builders on hand-built cases (fast) and the PETS09 study (slow)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest


def test_builders_count_bins_per_identity() -> None:
    from simnet.vision.study import study_builders

    rng = np.random.default_rng(0)
    n = 60
    ids = np.repeat([1, 2, 3], n)
    s2t = np.tile(np.linspace(-0.6, 0.6, n), 3)
    s2t[-n:] = np.nan  # identity 3 has no orientation at all
    feats = rng.standard_normal((3 * n, 4))
    builders = study_builders(np.random.default_rng(1), bins=[4])
    labels, bins, counts = builders["mean"](feats, s2t, ids)
    assert labels.tolist() == [1, 2, 3] and counts.tolist() == [[n], [n], [n]]
    np.testing.assert_allclose(bins[0, 0], feats[:n].mean(axis=0), rtol=1e-5)
    _, full, fc = builders["full"](feats, s2t, ids)
    assert full.shape == (3, n, 4) and (fc == 1).all()
    _, ori, oc = builders["orientation-4"](feats, s2t, ids)
    assert (oc[:2] > 0).sum() == 8 and oc[:2].sum() == 2 * n
    # no S2T: the identity keeps its mean as its one bin
    assert oc[2].tolist() == [n, 0, 0, 0]
    np.testing.assert_allclose(ori[2, 0], feats[-n:].mean(axis=0), rtol=1e-5)
    _, _, rc = builders["random-2"](feats, s2t, ids)
    assert rc.sum() == 3 * n and (rc > 0).all()


@pytest.mark.slow
def test_pets09_reid_study(mot15_dir: Path, tmp_path: Path, torch_mod, mediapipe_mod) -> None:
    """Train on TUD-Campus + TUD-Stadtmitte, evaluate on PETS09-S2L1 (about 10 minutes)."""
    import json

    from simnet.vision.study import _main

    assert _main(["--work", str(tmp_path), "--steps", "1500"]) == 0
    rows = json.loads((tmp_path / "reid_study.json").read_text())["table"]
    table = {(r["embedder"], r["representation"]): r for r in rows}
    full = table[("torch", "full")]
    assert full["gallery_size"] > 3500  # ~80 % of 4650 crops
    assert full["rank1"] > table[("torch", "mean")]["rank1"]
