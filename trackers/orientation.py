"""The shoulder-to-torso (S2T) ratio, the paper's orientation descriptor.

From four keypoints (right/left shoulder, right/left hip) with confidences ``c``, in image
coordinates (x right, y down)::

    p_w = ((c_Rs + c_Ls)(x_Rs - x_Ls) + (c_Rh + c_Lh)(x_Rh - x_Lh)) / Σc
    p_h = ((c_Rs + c_Rh)(y_Rh - y_Rs) + (c_Ls + c_Lh)(y_Lh - y_Ls)) / Σc
    r_S2T = p_w / p_h

``r_S2T`` is large and positive when the person faces away from the camera (their right side
is on the image right), large and negative when they face it, and near zero in profile.
It is undefined (NaN here) when all four confidences are zero or the torso length
``p_h <= 0``; such detections fall into no orientation bin.

Bin edges shared by every sensor are either uniform over a range (:func:`uniform_edges`) or
the k-means edges of :data:`KMEANS_EDGES` (:func:`binning_edges`).
"""

from __future__ import annotations

import numpy as np

RS, LS, RH, LH = 0, 1, 2, 3

BINNINGS: tuple[str, ...] = ("uniform", "kmeans")
"""How shared S2T bin edges are chosen: ``uniform`` over a range, or ``kmeans``."""

KMEANS_EDGES: dict[int, tuple[float, ...]] = {
    1: (-1.2079, 0.6389),
    2: (-1.2079, 0.0317, 0.6389),
    3: (-1.2079, -0.2986, 0.1685, 0.6389),
    4: (-1.2079, -0.3821, -0.1140, 0.2262, 0.6389),
    5: (-1.2079, -0.4485, -0.2495, -0.0339, 0.2654, 0.6389),
    6: (-1.2079, -0.7360, -0.4198, -0.2259, -0.0249, 0.2679, 0.6389),
    7: (-1.2079, -0.7388, -0.4395, -0.2643, -0.0919, 0.1208, 0.3578, 0.6389),
    8: (-1.2079, -0.7388, -0.4399, -0.2686, -0.1042, 0.0846, 0.3000, 0.4574, 0.6389),
}
"""Shared k-means S2T edges for ``L = 1…8`` bins, fitted as the paper's re-ID study bins a
gallery (1-d k-means over S2T ratios, edges at the midpoints between sorted centroids,
outer bins open-ended) on a reference sample that no table evaluates: the BlazePose ratios
of the 1,134 ground-truth boxes of TUD-Campus and TUD-Stadtmitte with a defined ratio
(``scripts/fit_orientation_edges.py``, k-means++ seeded by 0)."""


def s2t_ratio(keypoints: np.ndarray) -> np.ndarray:
    """Signed shoulder-to-torso ratio of each detection.

    Parameters
    ----------
    keypoints : ndarray, shape (..., 4, 3)
        (Rs, Ls, Rh, Lh) × (x, y, confidence), pixels, y down; confidences >= 0.

    Returns
    -------
    ndarray, shape (...,), float64
        ``p_w / p_h`` (dimensionless); NaN where undefined.
    """
    k = np.asarray(keypoints, dtype=np.float64)
    if k.shape[-2:] != (4, 3):
        raise ValueError(f"keypoints must have shape (..., 4, 3), got {k.shape}")
    x, y, c = k[..., 0], k[..., 1], k[..., 2]
    # Pairs (Rs, Ls) and (Rh, Lh) for the width, (Rs, Rh) and (Ls, Lh) for the height.
    w = (c[..., 0::2] + c[..., 1::2]) * (x[..., 0::2] - x[..., 1::2])
    p_w = w[..., 0] + w[..., 1]
    h = (c[..., :2] + c[..., 2:]) * (y[..., 2:] - y[..., :2])
    p_h = h[..., 0] + h[..., 1]
    # The common factor 1/Σc cancels in the ratio; it only matters for the sign test on p_h,
    # where Σc > 0 leaves the sign unchanged.
    valid = (c[..., 0] + c[..., 1] + c[..., 2] + c[..., 3] > 0) & (p_h > 0)
    out = np.full(p_h.shape, np.nan)
    np.divide(p_w, p_h, out=out, where=valid)
    return out


def uniform_edges(n_bins: int, low: float = -1.0, high: float = 1.0) -> np.ndarray:
    """``n_bins + 1`` equally spaced S2T bin edges over ``[low, high]``.

    Raises
    ------
    ValueError
        If ``n_bins < 1`` or ``low >= high``.
    """
    if n_bins < 1 or not low < high:
        raise ValueError(f"need n_bins >= 1 and low < high, got {n_bins}, {low}, {high}")
    return np.linspace(low, high, n_bins + 1)


def orientation_bin(ratios: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """Index of the S2T bin ``[b_{l-1}, b_l)`` holding each ratio.

    The two outer bins are open-ended: ratios below ``b_0`` go to bin 0 and ratios at or
    above ``b_L`` to bin ``L - 1``, so every defined ratio has a bin.

    Parameters
    ----------
    ratios : ndarray, shape (...,)
        S2T ratios, NaN where undefined.
    edges : ndarray, shape (L + 1,)
        Strictly increasing bin edges shared by all sensors.

    Returns
    -------
    ndarray, shape (...,), int64
        Bin in ``0 .. L-1``, or -1 where the ratio is undefined.
    """
    edges = np.asarray(edges, dtype=np.float64)
    if edges.ndim != 1 or len(edges) < 2 or np.any(np.diff(edges) <= 0):
        raise ValueError(f"edges must be a strictly increasing 1-d array of >= 2 values: {edges}")
    r = np.asarray(ratios, dtype=np.float64)
    bins = np.searchsorted(edges[1:-1], r, side="right").astype(np.int64)
    return np.where(np.isnan(r), -1, bins)


def binning_edges(binning: str, n_bins: int, low: float = -1.0, high: float = 1.0) -> np.ndarray:
    """Shared S2T edges ``(n_bins + 1,)``: uniform over ``[low, high]``, or the k-means
    edges of :data:`KMEANS_EDGES` (which ignore ``low`` and ``high``).

    Raises
    ------
    ValueError
        An unknown ``binning``, or ``kmeans`` with a number of bins outside the table.
    """
    if binning == "uniform":
        return uniform_edges(n_bins, low, high)
    if binning != "kmeans":
        raise ValueError(f"orientation binning must be one of {BINNINGS}, got {binning!r}")
    if n_bins not in KMEANS_EDGES:
        raise ValueError(f"k-means edges exist for 1 to {max(KMEANS_EDGES)} bins, got {n_bins}")
    return np.array(KMEANS_EDGES[n_bins])
