"""Crop geometry: margins, clipping, padding, and the crop-to-image transform (exact cases)."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.vision.crops import clip_to_image, crop_regions, expand_boxes


def test_expand_boxes_adds_margin_per_side() -> None:
    out = expand_boxes(np.array([[10.0, 20.0, 40.0, 80.0]]), 0.25)
    np.testing.assert_allclose(out, [[0.0, 0.0, 60.0, 120.0]])


def test_clip_to_image_and_empty_boxes() -> None:
    boxes = np.array([[-5.0, 10.0, 20.0, 20.0], [700.0, 0.0, 10.0, 10.0]])
    np.testing.assert_allclose(clip_to_image(boxes, 640, 480), [[0, 10, 15, 20], [640, 0, 0, 10]])


def test_crop_regions_keep_aspect_centres_box() -> None:
    origin, scale = crop_regions(np.array([[100.0, 50.0, 50.0, 100.0]]), (64, 64), True)
    np.testing.assert_allclose(scale, [[0.64, 0.64]])
    # centre (125, 100) maps to the canvas centre (32, 32)
    np.testing.assert_allclose(origin + 32 / scale, [[125.0, 100.0]])


def test_crop_pixels_and_inverse_transform(cv2_mod) -> None:
    from simnet.vision.crops import crop_boxes

    img = np.zeros((100, 200, 3), np.uint8)
    img[20:60, 50:70] = (10, 200, 30)  # a 20 x 40 px green block
    crops, tf = crop_boxes(img, np.array([[50.0, 20.0, 20.0, 40.0]]), (10, 20))
    assert crops.shape == (1, 20, 10, 3)
    assert (crops[0] == (10, 200, 30)).all()  # exact: scale 0.5 of a uniform block
    back = tf.to_image(np.array([[[0.0, 0.0], [10.0, 20.0]]]))
    np.testing.assert_allclose(back, [[[50.0, 20.0], [70.0, 60.0]]])


def test_crop_outside_image_is_padded(cv2_mod) -> None:
    from simnet.vision.crops import crop_boxes

    img = np.full((50, 50, 3), 255, np.uint8)
    crops, tf = crop_boxes(img, np.array([[-25.0, 0.0, 50.0, 50.0], [60, 60, 5, 5]]), (50, 50))
    assert tf.valid.tolist() == [True, False]
    assert (crops[0][:, :24] == 0).all() and (crops[0][:, 26:] == 255).all()
    assert (crops[1] == 0).all()


@pytest.mark.parametrize("margin", [0.0, 0.25])
def test_transform_roundtrip_random_points(margin: float, cv2_mod) -> None:
    from simnet.vision.crops import crop_boxes

    rng = np.random.default_rng(3)
    boxes = np.column_stack(
        [rng.uniform(0, 500, 5), rng.uniform(0, 300, 5), rng.uniform(10, 80, (5, 2))]
    )
    _, tf = crop_boxes(
        np.zeros((480, 640, 3), np.uint8), boxes, (64, 128), margin, keep_aspect=True
    )
    grown = expand_boxes(boxes, margin)
    centre = grown[:, :2] + grown[:, 2:] / 2
    np.testing.assert_allclose(tf.to_image(np.full((5, 1, 2), [32.0, 64.0]))[:, 0], centre)
