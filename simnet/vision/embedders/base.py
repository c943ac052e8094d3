"""The embedder interface: batches of person crops in, unit-norm feature vectors out."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import Any

import numpy as np

from simnet.vision.crops import crop_boxes


def l2_normalize(x: np.ndarray, eps: float = 1e-12) -> np.ndarray:
    """Rows of ``x (n, D)`` scaled to unit Euclidean norm (zero rows stay zero), float32."""
    x = np.asarray(x, dtype=np.float32)
    norm = np.linalg.norm(x, axis=1, keepdims=True)
    return x / np.maximum(norm, eps)


class Embedder(ABC):
    """Maps person crops to re-ID features.

    Attributes
    ----------
    kind : str
        Registry name (``color-hist``, ``torch``).
    dim : int
        Feature dimension ``D``.
    input_size : tuple of int
        ``(width, height)`` px of the crops :meth:`embed` expects.
    """

    kind: str
    dim: int
    input_size: tuple[int, int]

    @abstractmethod
    def embed(self, crops: np.ndarray) -> np.ndarray:
        """Features of a batch of crops.

        Parameters
        ----------
        crops : ndarray, shape (n, h, w, 3), uint8
            BGR crops of size :attr:`input_size`.

        Returns
        -------
        ndarray, shape (n, D), float32
            Unit-norm features.
        """

    @abstractmethod
    def config(self) -> dict[str, Any]:
        """JSON-able description that determines the output (part of the feature-cache key)."""

    def embed_boxes(self, image: np.ndarray, boxes: np.ndarray) -> np.ndarray:
        """Features ``(n, D)`` of the boxes ``(n, 4)`` ltwh of one BGR frame."""
        if len(boxes) == 0:
            return np.zeros((0, self.dim), np.float32)
        crops, _ = crop_boxes(image, boxes, self.input_size, margin=0.0)
        return self.embed(crops)
