"""Quantities a dataset does not record but the sensor models need: visibility, orientation."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from simnet.datasets.orientation import relative_heading
from simnet.datasets.tables import BoxTable, Sequence
from simnet.sensing.occlusion import visible_fraction


def estimate_visibility(table: BoxTable, image: tuple[int, int], grid: int = 10) -> np.ndarray:
    """Visible fraction ``(n,)`` of every box from the other boxes of its frame.

    Depth order follows the image: a box whose bottom edge is lower is taken to be nearer
    (people standing on a ground plane below a camera above their feet). Truncation at the
    image border counts as not visible.
    """
    out = np.ones(len(table))
    for f in table.frames:
        s = table.at(int(f))
        b = table.boxes[s]
        out[s] = visible_fraction(b, -(b[:, 1] + b[:, 3]), image, grid)
    return out


def annotate(seq: Sequence, hfov: float, half_window: int = 5) -> Sequence:
    """Fill unknown ground-truth visibility and the heading columns of ``seq``.

    Parameters
    ----------
    seq : Sequence
    hfov : float
        Assumed horizontal field of view, rad (focal length of the image-plane orientation
        estimate).
    half_window : int
        Half window, frames, of the motion estimate.
    """
    gt = seq.gt
    vis = gt.visibility
    if len(gt) and np.isnan(vis).any():
        est = estimate_visibility(gt, (seq.width, seq.height))
        vis = np.where(np.isnan(vis), est, vis)
    focal = 0.5 * seq.width / np.tan(0.5 * hfov)
    rel, heading, vel = relative_heading(gt, focal, seq.fps, half_window)
    gt = gt.with_columns(visibility=vis, rel_heading=rel, heading=heading, velocity=vel)
    return replace(seq, gt=gt)
