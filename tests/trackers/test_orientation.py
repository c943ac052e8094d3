"""The S2T ratio on hand-built keypoints, its undefined cases, and orientation bins."""

from __future__ import annotations

import numpy as np
import pytest

from trackers.orientation import orientation_bin, s2t_ratio, uniform_edges


def _kps(xrs, xls, xrh, xlh, y_sh=100.0, y_hip=160.0, conf=(1.0, 1.0, 1.0, 1.0)):
    return np.array(
        [[xrs, y_sh, conf[0]], [xls, y_sh, conf[1]], [xrh, y_hip, conf[2]], [xlh, y_hip, conf[3]]]
    )


def test_facing_away_is_positive_and_facing_camera_negative() -> None:
    away = _kps(130, 90, 125, 95)  # right side on the image right
    facing = _kps(90, 130, 95, 125)
    # p_w = (2*40 + 2*30)/4 = 35; p_h = (2*60 + 2*60)/4 = 60.
    assert s2t_ratio(away) == pytest.approx(35 / 60)
    assert s2t_ratio(facing) == pytest.approx(-35 / 60)


def test_confidence_weighting_exact() -> None:
    k = _kps(130, 90, 110, 100, conf=(1.0, 0.5, 0.2, 0.3))
    k[2, 1] = 150.0  # right hip higher than the left one
    total = 2.0
    p_w = ((1.0 + 0.5) * 40 + (0.2 + 0.3) * 10) / total
    p_h = ((1.0 + 0.2) * (150 - 100) + (0.5 + 0.3) * (160 - 100)) / total
    assert s2t_ratio(k) == pytest.approx(p_w / p_h)


def test_undefined_cases_are_nan() -> None:
    zero_conf = _kps(130, 90, 125, 95, conf=(0, 0, 0, 0))
    upside_down = _kps(130, 90, 125, 95, y_sh=160.0, y_hip=100.0)  # p_h < 0
    flat = _kps(130, 90, 125, 95, y_sh=100.0, y_hip=100.0)  # p_h = 0
    r = s2t_ratio(np.stack([zero_conf, upside_down, flat]))
    assert np.isnan(r).all()


def test_vectorized_shape_and_bad_shape() -> None:
    k = np.stack([_kps(130, 90, 125, 95)] * 6).reshape(2, 3, 4, 3)
    assert s2t_ratio(k).shape == (2, 3)
    with pytest.raises(ValueError, match="4, 3"):
        s2t_ratio(np.zeros((5, 3, 3)))


def test_bins_are_half_open_with_open_ends() -> None:
    edges = uniform_edges(4, -1.0, 1.0)  # [-1, -0.5, 0, 0.5, 1]
    r = np.array([-5.0, -1.0, -0.5, -0.01, 0.0, 0.49, 0.5, 1.0, 7.0, np.nan])
    np.testing.assert_array_equal(orientation_bin(r, edges), [0, 0, 1, 1, 2, 2, 3, 3, 3, -1])
    with pytest.raises(ValueError):
        orientation_bin(r, np.array([0.0, 0.0, 1.0]))
    with pytest.raises(ValueError):
        uniform_edges(0)
