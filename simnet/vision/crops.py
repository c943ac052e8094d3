"""Crops of boxes out of frames: margins, clipping to the image, resizing, batching.

A crop maps the (expanded) box region of an image onto a fixed ``out_w`` x ``out_h`` canvas
by one affine warp: ``crop_xy = scale * (image_xy - origin)``. Parts of the region outside
the image are filled with ``pad_value``. :class:`CropTransform` keeps ``origin`` and
``scale`` per crop so that points found in a crop (pose keypoints) map back to image pixels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from simnet.vision import deps


def expand_boxes(boxes: np.ndarray, margin: float) -> np.ndarray:
    """Boxes grown by ``margin`` of their width/height on every side.

    Parameters
    ----------
    boxes : ndarray, shape (n, 4)
        ``left, top, width, height`` px.
    margin : float
        Fraction of the box size added on each side (0.25 makes a box 1.5 times as wide
        and as tall, centred on the original).

    Returns
    -------
    ndarray, shape (n, 4), float64
    """
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    grow = b[:, 2:] * margin
    return np.concatenate([b[:, :2] - grow, b[:, 2:] + 2.0 * grow], axis=1)


def clip_to_image(boxes: np.ndarray, width: int, height: int) -> np.ndarray:
    """Boxes ``(n, 4)`` ltwh intersected with ``[0, width] x [0, height]`` (empty: size 0)."""
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    x0 = np.clip(b[:, 0], 0.0, width)
    y0 = np.clip(b[:, 1], 0.0, height)
    x1 = np.clip(b[:, 0] + b[:, 2], 0.0, width)
    y1 = np.clip(b[:, 1] + b[:, 3], 0.0, height)
    return np.stack([x0, y0, np.maximum(x1 - x0, 0.0), np.maximum(y1 - y0, 0.0)], axis=1)


@dataclass(frozen=True)
class CropTransform:
    """Where each crop came from: ``crop_xy = scale * (image_xy - origin)``.

    Attributes
    ----------
    origin : ndarray, shape (n, 2)
        Image point (px) mapped to the crop's top-left corner.
    scale : ndarray, shape (n, 2)
        Crop pixels per image pixel along x and y.
    valid : ndarray, shape (n,), bool
        False where the box does not overlap the image (the crop is all padding).
    """

    origin: np.ndarray
    scale: np.ndarray
    valid: np.ndarray

    def to_image(self, xy: np.ndarray) -> np.ndarray:
        """Crop coordinates ``(n, ..., 2)`` to image pixels."""
        xy = np.asarray(xy, dtype=np.float64)
        extra = (slice(None),) + (None,) * (xy.ndim - 2) + (slice(None),)
        return self.origin[extra] + xy / self.scale[extra]


def crop_regions(
    boxes: np.ndarray, out_size: tuple[int, int], keep_aspect: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Origins and scales mapping each box onto an ``out_size = (w, h)`` canvas.

    With ``keep_aspect`` the box is scaled uniformly to fit and centred (the canvas then
    shows some context beside or above the box); otherwise it is stretched to fill.

    Returns
    -------
    origin : ndarray, shape (n, 2)
    scale : ndarray, shape (n, 2)
    """
    b = np.asarray(boxes, dtype=np.float64).reshape(-1, 4)
    out = np.array(out_size, dtype=np.float64)
    size = np.maximum(b[:, 2:], 1e-6)
    scale = out[None, :] / size
    if keep_aspect:
        s = scale.min(axis=1, keepdims=True)
        scale = np.repeat(s, 2, axis=1)
    centre = b[:, :2] + 0.5 * b[:, 2:]
    origin = centre - 0.5 * out[None, :] / scale
    return origin, scale


def crop_boxes(
    image: np.ndarray,
    boxes: np.ndarray,
    out_size: tuple[int, int],
    margin: float = 0.0,
    keep_aspect: bool = False,
    pad_value: int = 0,
    letterbox: bool = False,
) -> tuple[np.ndarray, CropTransform]:
    """Crop, pad and resize every box of one image into a batch.

    Parameters
    ----------
    image : ndarray, shape (H, W, 3), uint8
        BGR frame.
    boxes : ndarray, shape (n, 4)
        ``left, top, width, height`` px (may extend past the image).
    out_size : tuple of int
        ``(width, height)`` of each crop, px.
    margin : float
        Context added around each box, as a fraction of its size per side
        (see :func:`expand_boxes`).
    keep_aspect : bool
        Scale uniformly and centre instead of stretching.
    pad_value : int
        Grey level of the canvas outside the image.
    letterbox : bool
        With ``keep_aspect``, also fill the canvas outside the (expanded) box with
        ``pad_value``, so that only the box and its margin are seen (not the neighbours
        beside a tall box on a square canvas).

    Returns
    -------
    crops : ndarray, shape (n, out_h, out_w, 3), uint8
    transform : CropTransform
    """
    cv2 = deps.cv2()
    h, w = image.shape[:2]
    region = expand_boxes(boxes, margin)
    origin, scale = crop_regions(region, out_size, keep_aspect)
    out_w, out_h = int(out_size[0]), int(out_size[1])
    crops = np.full((len(region), out_h, out_w, 3), pad_value, np.uint8)
    valid = clip_to_image(region, w, h)[:, 2:].min(axis=1) > 0
    for i in np.flatnonzero(valid):
        sx, sy = scale[i]
        # cv2 samples the source at pixel centres: dst(x) = src((x + 0.5) / s - 0.5 + origin)
        m = np.array(
            [
                [sx, 0.0, -sx * origin[i, 0] + 0.5 * sx - 0.5],
                [0.0, sy, -sy * origin[i, 1] + 0.5 * sy - 0.5],
            ]
        )
        crops[i] = cv2.warpAffine(
            image,
            m,
            (out_w, out_h),
            flags=cv2.INTER_LINEAR,
            borderMode=cv2.BORDER_CONSTANT,
            borderValue=(pad_value,) * 3,
        )
    if keep_aspect and letterbox:
        lo = np.floor((region[:, :2] - origin) * scale).astype(np.int64)
        hi = np.ceil((region[:, :2] + region[:, 2:] - origin) * scale).astype(np.int64)
        lo = np.clip(lo, 0, [out_w, out_h])
        hi = np.clip(hi, 0, [out_w, out_h])
        for i in range(len(crops)):
            crops[i, :, : lo[i, 0]] = pad_value
            crops[i, :, hi[i, 0] :] = pad_value
            crops[i, : lo[i, 1]] = pad_value
            crops[i, hi[i, 1] :] = pad_value
    return crops, CropTransform(origin, scale, valid)
