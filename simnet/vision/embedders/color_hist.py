"""``color-hist``: HSV colour histograms over horizontal body stripes (no weights).

Each crop is cut into ``stripes`` horizontal bands (head to feet). In each band three
marginal histograms are taken — hue (``h_bins``, each pixel's vote weighted by its
saturation, since hue is meaningless for greys), saturation (``s_bins``) and value
(``v_bins``) — with pixels weighted by an Epanechnikov profile across the crop so the
background at the sides counts less. Each histogram is normalized to sum 1, square-rooted
(Hellinger embedding: Euclidean distances between the results are Hellinger distances),
and the concatenation is scaled to unit norm: ``D = stripes · (h_bins + s_bins + v_bins)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from simnet.vision import deps
from simnet.vision.embedders.base import Embedder, l2_normalize


class ColorHistEmbedder(Embedder):
    """Stripe-wise HSV histograms.

    Parameters
    ----------
    stripes : int
        Horizontal bands per crop.
    h_bins, s_bins, v_bins : int
        Histogram bins of hue, saturation, value.
    input_size : tuple of int
        ``(width, height)`` of the crops, px.
    """

    kind = "color-hist"

    def __init__(
        self,
        stripes: int = 6,
        h_bins: int = 16,
        s_bins: int = 8,
        v_bins: int = 8,
        input_size: tuple[int, int] = (32, 64),
    ) -> None:
        if min(stripes, h_bins, s_bins, v_bins) < 1:
            raise ValueError("stripes and bins must be >= 1")
        self.stripes, self.h_bins, self.s_bins, self.v_bins = stripes, h_bins, s_bins, v_bins
        self.input_size = (int(input_size[0]), int(input_size[1]))
        self.dim = stripes * (h_bins + s_bins + v_bins)
        w, h = self.input_size
        if h < stripes:
            raise ValueError(f"crop height {h} px is below the number of stripes {stripes}")
        x = (np.arange(w) + 0.5) / w * 2.0 - 1.0
        self._wx = np.clip(1.0 - x * x, 0.0, None)  # (w,)
        self._stripe = (np.arange(h) * stripes) // h  # (h,)

    def config(self) -> dict[str, Any]:
        return {
            "kind": self.kind,
            "stripes": self.stripes,
            "bins": [self.h_bins, self.s_bins, self.v_bins],
            "input_size": list(self.input_size),
        }

    def embed(self, crops: np.ndarray) -> np.ndarray:
        cv2 = deps.cv2()
        crops = np.asarray(crops, dtype=np.uint8)
        n, h, w = crops.shape[:3]
        if (w, h) != self.input_size:
            raise ValueError(f"crops must be {self.input_size} (w, h), got {(w, h)}")
        if n == 0:
            return np.zeros((0, self.dim), np.float32)
        hsv = cv2.cvtColor(crops.reshape(n * h, w, 3), cv2.COLOR_BGR2HSV).reshape(n, h, w, 3)
        hue = hsv[..., 0].astype(np.int64)
        sat = hsv[..., 1].astype(np.int64)
        val = hsv[..., 2].astype(np.int64)
        weight = np.broadcast_to(self._wx[None, None, :], (n, h, w))
        cell = np.arange(n)[:, None, None] * self.stripes + self._stripe[None, :, None]
        cell = np.broadcast_to(cell, (n, h, w))
        parts = [
            self._hist(cell, (hue * self.h_bins) // 180, self.h_bins, weight * sat / 255.0),
            self._hist(cell, (sat * self.s_bins) // 256, self.s_bins, weight),
            self._hist(cell, (val * self.v_bins) // 256, self.v_bins, weight),
        ]
        feats = np.concatenate(parts, axis=2).reshape(n, self.dim)
        return l2_normalize(feats)

    def _hist(
        self, cell: np.ndarray, bins: np.ndarray, n_bins: int, weight: np.ndarray
    ) -> np.ndarray:
        """Normalized, square-rooted histograms ``(n, stripes, n_bins)``."""
        n_cells = cell.shape[0] * self.stripes
        flat = (cell * n_bins + np.minimum(bins, n_bins - 1)).ravel()
        counts = np.bincount(flat, weights=weight.ravel(), minlength=n_cells * n_bins)
        hist = counts.reshape(-1, self.stripes, n_bins)
        total = hist.sum(axis=2, keepdims=True)
        return np.sqrt(hist / np.maximum(total, 1e-12))
