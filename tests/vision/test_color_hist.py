"""The color-hist embedder on hand-built crops with exactly known histograms."""

from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture
def embedder(cv2_mod):
    from simnet.vision.embedders.color_hist import ColorHistEmbedder

    return ColorHistEmbedder(stripes=2, h_bins=6, s_bins=4, v_bins=4, input_size=(8, 8))


def test_uniform_saturated_crop_is_one_hot_per_stripe(embedder, cv2_mod) -> None:
    # pure red: OpenCV hue 0, saturation 255, value 255
    crop = np.zeros((1, 8, 8, 3), np.uint8)
    crop[..., 2] = 255
    f = embedder.embed(crop)[0]
    assert f.shape == (embedder.dim,) == (28,)
    expected = np.zeros((2, 14))
    expected[:, 0] = 1.0  # hue bin 0
    expected[:, 6 + 3] = 1.0  # saturation bin 3 (255)
    expected[:, 10 + 3] = 1.0  # value bin 3 (255)
    np.testing.assert_allclose(f, expected.ravel() / np.sqrt(6), atol=1e-6)


def test_grey_crop_has_no_hue_votes(embedder) -> None:
    crop = np.full((1, 8, 8, 3), 100, np.uint8)  # saturation 0, value 100 -> bin 1
    f = embedder.embed(crop)[0].reshape(2, 14)
    assert (f[:, :6] == 0).all()
    np.testing.assert_allclose(f[:, 6], 0.5, atol=1e-6)  # sat bin 0, 4 ones in all
    np.testing.assert_allclose(f[:, 10 + 1], 0.5, atol=1e-6)


def test_stripes_separate_top_and_bottom(embedder) -> None:
    a = np.zeros((1, 8, 8, 3), np.uint8)
    a[:, :4, :, 2] = 255  # red top
    a[:, 4:, :, 0] = 255  # blue bottom
    b = a[:, ::-1].copy()  # blue top, red bottom
    fa, fb = embedder.embed(np.concatenate([a, b]))
    assert fa @ fb < 0.75  # same colours, different places
    assert embedder.embed(a)[0] @ fa == pytest.approx(1.0, abs=1e-6)


def test_wrong_crop_size_is_rejected(embedder) -> None:
    with pytest.raises(ValueError, match="crops must be"):
        embedder.embed(np.zeros((1, 9, 8, 3), np.uint8))
