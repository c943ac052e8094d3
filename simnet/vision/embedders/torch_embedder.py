"""``torch``: features from a torch module (the project's CNN or a user's TorchScript)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from simnet.vision import deps
from simnet.vision.embedders.base import Embedder, l2_normalize
from simnet.vision.embedders.cnn import CnnConfig, to_tensor
from simnet.vision.embedders.weights import LoadedWeights, load_weights


class TorchEmbedder(Embedder):
    """Runs a network in eval mode on the CPU, in batches, without gradients.

    Parameters
    ----------
    module : torch.nn.Module
        Maps ``(n, 3, H, W)`` float images in [0, 1] (BGR) to ``(n, D)`` features.
    input_size : tuple of int
        ``(width, height)`` of the crops.
    identity : dict
        What identifies the weights (e.g. their SHA-256) in :meth:`config`.
    batch_size : int
        Crops per forward pass.
    """

    kind = "torch"

    def __init__(
        self,
        module: Any,
        input_size: tuple[int, int],
        identity: dict[str, Any],
        batch_size: int = 64,
    ) -> None:
        self.module = module.eval()
        self.input_size = (int(input_size[0]), int(input_size[1]))
        self.identity = dict(identity)
        self.batch_size = int(batch_size)
        w, h = self.input_size
        self.dim = int(self._forward(np.zeros((1, h, w, 3), np.uint8)).shape[1])

    @classmethod
    def from_file(
        cls,
        path: str | Path,
        input_size: tuple[int, int] | None = None,
        config: CnnConfig | None = None,
        batch_size: int = 64,
    ) -> TorchEmbedder:
        """Load weights (see :func:`~.weights.load_weights`) and wrap them."""
        loaded: LoadedWeights = load_weights(path, config=config, input_size=input_size)
        if loaded.config is not None:
            size = loaded.config.input_size
        else:
            size = input_size if input_size is not None else CnnConfig().input_size
        identity = {"weights_sha256": loaded.sha256, "weights_kind": loaded.kind}
        return cls(loaded.module, size, identity, batch_size)

    def config(self) -> dict[str, Any]:
        return {"kind": self.kind, "input_size": list(self.input_size), **self.identity}

    def _forward(self, crops: np.ndarray) -> np.ndarray:
        torch = deps.torch()
        with torch.inference_mode():
            out = self.module(to_tensor(np.ascontiguousarray(crops)))
        if isinstance(out, tuple | list):
            out = out[-1]
        return out.detach().cpu().numpy().astype(np.float32)

    def embed(self, crops: np.ndarray) -> np.ndarray:
        crops = np.asarray(crops, dtype=np.uint8)
        n, h, w = crops.shape[:3]
        if (w, h) != self.input_size:
            raise ValueError(f"crops must be {self.input_size} (w, h), got {(w, h)}")
        if n == 0:
            return np.zeros((0, self.dim), np.float32)
        parts = [
            self._forward(crops[i : i + self.batch_size]) for i in range(0, n, self.batch_size)
        ]
        return l2_normalize(np.concatenate(parts, axis=0))
