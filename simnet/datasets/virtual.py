"""Virtual cameras cut from one recorded view: by image region and/or by time window.

Region split
------------
``split_regions(width, height, count, overlap)`` tiles the image into ``count`` strips along
``x`` (or ``y``) of equal size ``s`` whose neighbours share ``overlap · s`` pixels, so
``count · s - (count - 1) · overlap · s`` equals the image side. A box belongs to a region when
at least ``min_inside`` of its in-image area lies inside the region; a box that reaches that
share in no region goes to the region holding most of it, so every box lands in at least one
camera. Boxes are clipped to their region and shifted into its coordinates; visibility is
multiplied by the inside fraction (truncation). Identities are kept (global across cameras).

Time window
-----------
Frames ``first..last`` of the source become frames ``1..last - first + 1``; the sequence's
``time_offset`` moves by ``(first - 1) / fps`` so the virtual camera keeps the source clock.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from simnet.datasets.tables import BoxTable, Sequence

Region = tuple[float, float, float, float]


def split_regions(
    width: float, height: float, count: int, overlap: float = 0.0, axis: str = "x"
) -> list[Region]:
    """``count`` regions ``(left, top, right, bottom)`` px tiling the image along ``axis``."""
    if count < 1 or not 0 <= overlap < 1:
        raise ValueError(f"need count >= 1 and 0 <= overlap < 1, got {count}, {overlap}")
    side = width if axis == "x" else height
    size = side / (count - (count - 1) * overlap)
    step = size * (1.0 - overlap)
    regions: list[Region] = []
    for k in range(count):
        a, b = k * step, min(k * step + size, side)
        regions.append((a, 0.0, b, float(height)) if axis == "x" else (0.0, a, float(width), b))
    return regions


def inside_fraction(boxes: np.ndarray, region: Region, image: tuple[int, int]) -> np.ndarray:
    """Share ``(n,)`` of each box's in-image area that lies inside ``region``."""
    x1, y1 = boxes[:, 0], boxes[:, 1]
    x2, y2 = x1 + boxes[:, 2], y1 + boxes[:, 3]
    ix1, iy1 = np.maximum(x1, 0.0), np.maximum(y1, 0.0)
    ix2, iy2 = np.minimum(x2, image[0]), np.minimum(y2, image[1])
    img_area = np.clip(ix2 - ix1, 0, None) * np.clip(iy2 - iy1, 0, None)
    rx1, ry1, rx2, ry2 = region
    w = np.clip(np.minimum(ix2, rx2) - np.maximum(ix1, rx1), 0, None)
    h = np.clip(np.minimum(iy2, ry2) - np.maximum(iy1, ry1), 0, None)
    out = np.zeros(len(boxes))
    np.divide(w * h, img_area, out=out, where=img_area > 0)
    return out


def region_members(
    boxes: np.ndarray,
    regions: list[Region],
    image: tuple[int, int],
    min_inside: float = 0.5,
) -> np.ndarray:
    """Boolean ``(n, len(regions))``: which regions each box belongs to (module docstring)."""
    frac = np.stack([inside_fraction(boxes, r, image) for r in regions], axis=1)
    member = frac >= min_inside
    orphan = ~member.any(axis=1) & (frac.max(axis=1) > 0)
    member[orphan, frac[orphan].argmax(axis=1)] = True
    return member


def crop_table(
    table: BoxTable,
    region: Region,
    image: tuple[int, int],
    regions: list[Region] | None = None,
    min_inside: float = 0.5,
) -> BoxTable:
    """The rows of ``table`` that belong to ``region``, in its coordinates.

    Parameters
    ----------
    table : BoxTable
    region : (left, top, right, bottom) px
    image : (width, height) px of the source image
    regions : list of regions, optional
        All regions of the split (for the "most of it" rule); default ``[region]``.
    min_inside : float
        Share of a box that must lie in a region.
    """
    regions = regions or [region]
    if region not in regions:
        raise ValueError("region must be one of regions")
    member = region_members(table.boxes, regions, image, min_inside)[:, regions.index(region)]
    sub = table.select(member)
    frac = inside_fraction(sub.boxes, region, image)
    rx1, ry1, rx2, ry2 = region
    b = sub.boxes
    x1 = np.clip(b[:, 0], rx1, rx2)
    y1 = np.clip(b[:, 1], ry1, ry2)
    x2 = np.clip(b[:, 0] + b[:, 2], rx1, rx2)
    y2 = np.clip(b[:, 1] + b[:, 3], ry1, ry2)
    boxes = np.stack([x1 - rx1, y1 - ry1, x2 - x1, y2 - y1], axis=1)
    vis = np.where(np.isfinite(sub.visibility), sub.visibility, 1.0) * frac
    return sub.with_columns(boxes=boxes, visibility=vis)


def window_table(table: BoxTable, first: int, last: int) -> BoxTable:
    """Rows of frames ``first..last`` renumbered to start at 1."""
    keep = (table.frame >= first) & (table.frame <= last)
    sub = table.select(keep)
    return sub.with_columns(frame=sub.frame - (first - 1))


def virtual_camera(
    seq: Sequence,
    name: str,
    region: Region | None = None,
    regions: list[Region] | None = None,
    frames: tuple[int, int] | None = None,
    min_inside: float = 0.5,
) -> Sequence:
    """A sequence cut from ``seq`` by image region and/or frame window (module docstring).

    Parameters
    ----------
    seq : Sequence
        The source camera.
    name : str
        Name of the virtual camera.
    region : (left, top, right, bottom) px, optional
        Image region; None keeps the whole image.
    regions : list of regions, optional
        All regions of a split (boxes between regions go to the one holding most of them).
    frames : (first, last), optional
        1-based inclusive source frame window; None keeps all frames.
    min_inside : float
        Share of a box that must lie inside the region.
    """
    gt, det, ign = seq.gt, seq.det, seq.ignored
    width, height, n_frames, offset = seq.width, seq.height, seq.n_frames, seq.time_offset
    if region is not None:
        image = (seq.width, seq.height)
        gt = crop_table(gt, region, image, regions, min_inside)
        ign = crop_table(ign, region, image, regions, min_inside)
        det = None if det is None else crop_table(det, region, image, regions, min_inside)
        width = round(region[2] - region[0])
        height = round(region[3] - region[1])
    if frames is not None:
        first, last = frames
        last = min(last, seq.n_frames)
        if first > last:
            raise ValueError(f"frame window {frames} outside 1..{seq.n_frames}")
        gt, ign = window_table(gt, first, last), window_table(ign, first, last)
        det = None if det is None else window_table(det, first, last)
        n_frames = last - first + 1
        offset = seq.time_offset + (first - 1) / seq.fps
    return replace(
        seq,
        name=name,
        width=width,
        height=height,
        n_frames=n_frames,
        gt=gt,
        det=det,
        ignored=ign,
        time_offset=offset,
    )
