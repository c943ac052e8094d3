"""Every figure function writes a non-empty PNG (and PDF) on small synthetic input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from PIL import Image
from scipy import stats

from analysis.animation import animate_topdown
from analysis.plots import (
    plot_accuracy_vs_bandwidth,
    plot_idf1_vs_latency,
    plot_idf1_vs_loss,
    plot_rank1_bars,
)
from analysis.stats import mean_ci, seed_summary, unit_bounded
from analysis.topdown import CameraModel, footprint, place_tracks, plot_topdown
from tests.analysis.fake_run import make_run


def _check_png(paths: list[Path]) -> None:
    png = next(p for p in paths if p.suffix == ".png")
    assert png.stat().st_size > 5000
    with Image.open(png) as im:
        assert im.size[0] > 300 and im.size[1] > 200
    assert all(p.stat().st_size > 0 for p in paths)


def _sweep_rows() -> pd.DataFrame:
    rng = np.random.default_rng(0)
    rows = []
    for policy, base in (("mean", 1e3), ("orientation", 4e3)):
        for period in (5, 10):
            for seed in range(3):
                for topo, loss, lat in (("ring", 0.1, 0.02), ("full", 0.3, 0.2)):
                    rows.append(
                        {
                            "policy": policy,
                            "setting": f"T={period}",
                            "seed": seed,
                            "bytes_per_node_s": base / period * (1 + 0.01 * seed),
                            "topology": topo,
                            "loss": loss,
                            "latency_s": lat,
                            "IDF1": 0.7 + 0.05 * rng.random(),
                        }
                    )
    return pd.DataFrame(rows)


def test_sweep_figures(tmp_path: Path) -> None:
    df = _sweep_rows()
    _check_png(plot_accuracy_vs_bandwidth(df, tmp_path / "bw"))
    _check_png(plot_idf1_vs_loss(df, tmp_path / "loss"))
    _check_png(plot_idf1_vs_latency(df, tmp_path / "lat"))


def test_rank1_bars(tmp_path: Path) -> None:
    df = pd.DataFrame(
        {
            "sequence": ["A", "A", "B", "B"],
            "representation": ["full", "mean"] * 2,
            "rank1": [0.93, 0.85, 0.97, 0.9],
            "gallery_size": [3713, 19, 5707, 26],
        }
    )
    _check_png(plot_rank1_bars(df, tmp_path / "rank1"))


def test_figure_input_errors(tmp_path: Path) -> None:
    with pytest.raises(KeyError, match="missing column"):
        plot_rank1_bars(pd.DataFrame({"sequence": ["A"]}), tmp_path / "x")
    with pytest.raises(ValueError, match="no rows"):
        plot_idf1_vs_loss(_sweep_rows().iloc[:0], tmp_path / "x")


def test_topdown_still_and_animation(tmp_path: Path) -> None:
    run = make_run(tmp_path / "run", seed=1)
    _check_png(plot_topdown(run, tmp_path / "top"))
    gif = animate_topdown(run, tmp_path / "anim", max_frames=4)
    with Image.open(gif) as im:
        assert im.n_frames == 4


def test_tracks_are_placed_at_their_person() -> None:
    truth = pd.DataFrame(
        {
            "camera": ["c"] * 2,
            "frame": [1, 1],
            "person_id": [1, 2],
            "left": [0.0, 100.0],
            "top": [0.0, 0.0],
            "width": [10.0, 10.0],
            "height": [20.0, 20.0],
            "x": [1.0, 2.0],
            "y": [3.0, 4.0],
        }
    )
    tracks = pd.DataFrame(
        {
            "camera": ["c"] * 2,
            "frame": [1, 1],
            "time": [0.0, 0.0],
            "global_id": [7, 8],
            "left": [101.0, 300.0],
            "top": [0.0, 0.0],
            "width": [10.0, 10.0],
            "height": [20.0, 20.0],
        }
    )
    placed = place_tracks(truth, tracks)
    assert placed[["global_id", "person_id", "x", "y"]].values.tolist() == [[7, 2, 2.0, 4.0]]


def test_footprint_geometry() -> None:
    """Camera 10 m up looking 45 deg down along +x: the optical axis hits the ground at 10 m."""
    cam = CameraModel("c", hfov=np.radians(1e-3), aspect=1.0, pitch=np.radians(-45.0))
    poly = footprint(0.0, 0.0, 10.0, 0.0, cam, max_range=100.0)
    np.testing.assert_allclose(poly[:, 0], 10.0, atol=1e-3)
    np.testing.assert_allclose(poly[:, 1], 0.0, atol=1e-3)
    up = CameraModel("c", hfov=np.radians(60.0), aspect=0.75, pitch=np.radians(30.0))
    far = footprint(0.0, 0.0, 5.0, np.pi / 2, up, max_range=30.0)
    np.testing.assert_allclose(np.hypot(far[:, 0], far[:, 1]), 30.0)  # never meets the ground
    assert (far[:, 1] > 0).all()  # looking along +y


def test_unit_metric_intervals_stay_in_zero_one() -> None:
    """Seeds near 1: the plain t-interval crosses 1; the logit one stays inside, holds the mean."""
    values = np.array([0.99, 0.55, 0.98, 1.0, 0.97])
    mean, _, hi = mean_ci(values)
    assert hi > 1.0  # the symmetric interval a reviewer objected to
    mean_u, lo_u, hi_u = mean_ci(values, unit=True)
    z = np.log(np.clip(values, 1e-3, 1 - 1e-3) / (1 - np.clip(values, 1e-3, 1 - 1e-3)))
    half = stats.t.ppf(0.975, 4) * z.std(ddof=1) / np.sqrt(5)
    assert mean_u == mean == pytest.approx(0.898)
    assert hi_u == pytest.approx(1 / (1 + np.exp(-(z.mean() + half))), abs=1e-12)
    assert 0.0 <= lo_u <= mean_u <= hi_u < 1.0
    assert lo_u == pytest.approx(min(mean, 1 / (1 + np.exp(-(z.mean() - half)))), abs=1e-12)
    assert unit_bounded("multicam_idf1") and unit_bounded("IDF1")
    assert not unit_bounded("MOTA") and not unit_bounded("bytes_per_node_s")
    assert not unit_bounded("fusion_agreement_time_mean")  # seconds
    assert not unit_bounded("fusion_agreement_never") and not unit_bounded("fusion_agreement_pairs")
    assert unit_bounded("fusion_consistent_pairs")  # a share of the cross-camera pairs
    assert unit_bounded("network_delivery_ratio") and unit_bounded("multicam_online_idf1")


def test_mean_ci_known_values() -> None:
    mean, lo, hi = mean_ci(np.array([1.0, 2.0, 3.0]))
    assert mean - lo == pytest.approx(hi - mean)
    # t_{0.975, 2} = 4.302652729911275, s = 1, n = 3
    assert mean == 2.0
    assert hi - mean == pytest.approx(4.302652729911275 / np.sqrt(3))
    assert mean_ci(np.array([5.0])) == (5.0, 5.0, 5.0)
    table = seed_summary(pd.DataFrame({"g": ["a", "a", "b"], "v": [1.0, 3.0, 7.0]}), ["g"], "v")
    assert table["mean"].tolist() == [2.0, 7.0] and table["n"].tolist() == [2, 1]
