"""Annotations on frames: track boxes coloured by global id, labels, truth boxes, a header."""

from __future__ import annotations

import numpy as np

from simnet.vision import deps
from simnet.vision.render.palette import id_color

_FONT_SCALE = 0.45


def _text_color(bg: tuple[int, int, int]) -> tuple[int, int, int]:
    b, g, r = bg
    luminance = 0.114 * b + 0.587 * g + 0.299 * r
    return (0, 0, 0) if luminance > 140 else (255, 255, 255)


def draw_label(img: np.ndarray, text: str, x: int, y: int, color: tuple[int, int, int]) -> None:
    """``text`` on a filled tag of ``color`` whose bottom-left corner is at ``(x, y)`` px."""
    cv2 = deps.cv2()
    (tw, th), base = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, _FONT_SCALE, 1)
    h, w = img.shape[:2]
    x = int(np.clip(x, 0, max(w - tw - 4, 0)))
    y = int(np.clip(y, th + base + 2, h))
    cv2.rectangle(img, (x, y - th - base - 2), (x + tw + 4, y), color, -1)
    cv2.putText(
        img, text, (x + 2, y - base), cv2.FONT_HERSHEY_SIMPLEX, _FONT_SCALE,
        _text_color(color), 1, cv2.LINE_AA,
    )  # fmt: skip


def draw_tracks(
    img: np.ndarray,
    boxes: np.ndarray,
    global_ids: np.ndarray,
    local_ids: np.ndarray | None = None,
    thickness: int = 2,
) -> np.ndarray:
    """Draw track boxes in place, coloured by global id, labelled ``global`` (``/local``).

    Parameters
    ----------
    img : ndarray, shape (H, W, 3), uint8
    boxes : ndarray, shape (k, 4)
        ``left, top, width, height`` px.
    global_ids : ndarray, shape (k,), int
    local_ids : ndarray, shape (k,), int, optional
        Local track ids, shown after the global id when given.
    thickness : int
        Box line width, px.
    """
    cv2 = deps.cv2()
    for j, (box, gid) in enumerate(zip(np.asarray(boxes), np.asarray(global_ids), strict=True)):
        color = id_color(int(gid))
        x0, y0 = round(box[0]), round(box[1])
        x1, y1 = round(box[0] + box[2]), round(box[1] + box[3])
        cv2.rectangle(img, (x0, y0), (x1, y1), color, thickness, cv2.LINE_AA)
        text = str(int(gid)) if local_ids is None else f"{int(gid)}/{int(local_ids[j])}"
        draw_label(img, text, x0, y0, color)
    return img


def draw_truth(
    img: np.ndarray, boxes: np.ndarray, color: tuple[int, int, int] = (255, 255, 255)
) -> np.ndarray:
    """Thin boxes (ground truth) in place."""
    cv2 = deps.cv2()
    for box in np.asarray(boxes):
        x0, y0 = round(box[0]), round(box[1])
        x1, y1 = round(box[0] + box[2]), round(box[1] + box[3])
        cv2.rectangle(img, (x0, y0), (x1, y1), color, 1, cv2.LINE_4)
    return img


def draw_header(img: np.ndarray, text: str) -> np.ndarray:
    """A dark strip with ``text`` across the top-left of the frame, in place."""
    draw_label(img, text, 0, 18, (32, 32, 32))
    return img
