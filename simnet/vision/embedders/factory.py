"""Choosing an embedder by name: the ``embedder`` section of a scenario or command line.

Example (YAML)::

    embedder: {kind: color-hist, stripes: 6}
    embedder: {kind: torch, weights: models/tud-reid.pt}          # a simnet checkpoint
    embedder: {kind: torch, weights: my_net.ts, input_size: [64, 128]}   # TorchScript

Relative weight paths resolve against ``base_dir`` (the scenario's folder).
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field

from simnet.configbase import Section
from simnet.errors import InputError
from simnet.vision.embedders.base import Embedder

EMBEDDER_KINDS: tuple[str, ...] = ("color-hist", "torch")


class EmbedderConfig(Section):
    """Which re-ID embedder computes appearance features from crops."""

    kind: Literal["color-hist", "torch"] = Field("color-hist", description="embedder family")
    weights: str | None = Field(
        None, description="torch: checkpoint, state dict or TorchScript file (required)"
    )
    input_size: tuple[int, int] | None = Field(
        None, description="crop width, height px (default: color-hist 32x64, torch from weights)"
    )
    stripes: int = Field(6, ge=1, description="color-hist: horizontal body stripes")
    bins: tuple[int, int, int] = Field((16, 8, 8), description="color-hist: H, S, V bins")
    batch_size: int = Field(64, ge=1, description="torch: crops per forward pass")


def build_embedder(cfg: EmbedderConfig, base_dir: Path | None = None) -> Embedder:
    """The embedder described by ``cfg``.

    Raises
    ------
    InputError
        ``torch`` without ``weights``, or weights that cannot be loaded.
    """
    if cfg.kind == "color-hist":
        from simnet.vision.embedders.color_hist import ColorHistEmbedder

        h, s, v = cfg.bins
        size = cfg.input_size if cfg.input_size is not None else (32, 64)
        return ColorHistEmbedder(cfg.stripes, h, s, v, input_size=size)
    if cfg.weights is None:
        raise InputError("the torch embedder needs a weights file", key="embedder.weights")
    from simnet.vision.embedders.torch_embedder import TorchEmbedder

    path = Path(cfg.weights).expanduser()
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    return TorchEmbedder.from_file(path, input_size=cfg.input_size, batch_size=cfg.batch_size)
