"""The project's re-ID network: a small residual CNN that trains in minutes on two CPU cores.

Architecture (input ``3 x H x W``, default 128 x 64, BGR scaled to [0, 1] then normalized
per channel)::

    stem     conv 5x5 stride 2, c channels, BN, ReLU            -> c   x H/2  x W/2
    stage 1  residual block c   -> 2c, stride 2                 -> 2c  x H/4  x W/4
    stage 2  residual block 2c  -> 4c, stride 2                 -> 4c  x H/8  x W/8
    stage 3  residual block 4c  -> 8c, stride 2                 -> 8c  x H/16 x W/16
    pool     global average + global max, concatenated          -> 16c
    embed    linear 16c -> D, then batch norm ("BNNeck")        -> D

A residual block is two 3x3 convolutions with batch norm and a 1x1 strided shortcut.
Training uses the pre-BN embedding for the triplet loss and the post-BN one, through a
linear classifier over training identities, for the identity loss; inference returns the
post-BN embedding scaled to unit norm.

The modules themselves are in :mod:`simnet.vision.embedders.net`, which imports torch and is
only imported when a network is built; this module (the config and its validation) works
without the vision extra.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

from simnet.errors import InputError
from simnet.vision import deps

#: Per-channel mean and std (BGR order) applied after scaling pixels to [0, 1].
PIXEL_MEAN = (0.406, 0.456, 0.485)
PIXEL_STD = (0.225, 0.224, 0.229)


@dataclass(frozen=True)
class CnnConfig:
    """Hyper-parameters that define the network (saved with its weights).

    Attributes
    ----------
    width : int
        Channels ``c`` of the stem (stages have 2c, 4c, 8c).
    dim : int
        Embedding dimension ``D``.
    input_size : tuple of int
        ``(width, height)`` of the input crops, px.
    n_classes : int
        Identities of the training set (size of the classifier; 0 = no classifier).
    """

    width: int = 24
    dim: int = 128
    input_size: tuple[int, int] = (64, 128)
    n_classes: int = 0

    def __post_init__(self) -> None:
        object.__setattr__(self, "input_size", tuple(int(v) for v in self.input_size))
        if self.width < 1 or self.dim < 1 or self.n_classes < 0:
            raise ValueError(f"invalid network config {self}")
        if min(self.input_size) < 16:
            raise ValueError(f"input_size must be at least 16 px per side, got {self.input_size}")

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able form (what is stored in a weights file)."""
        d = asdict(self)
        d["input_size"] = list(self.input_size)
        return d

    @classmethod
    def from_dict(cls, data: dict[str, Any], file: str | None = None) -> CnnConfig:
        """Inverse of :meth:`to_dict`, rejecting unknown keys with a clear error."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise InputError(f"unknown network config key(s) {unknown}", file=file, key="config")
        try:
            return cls(**data)
        except (TypeError, ValueError) as exc:
            raise InputError(f"invalid network config: {exc}", file=file, key="config") from None


def build_network(cfg: CnnConfig) -> Any:
    """A freshly initialized :class:`~simnet.vision.embedders.net.ReidNet` for ``cfg``."""
    deps.torch()  # the clear error when the extra is missing
    from simnet.vision.embedders.net import ReidNet

    return ReidNet(cfg.width, cfg.dim, cfg.n_classes)


def to_tensor(crops: Any) -> Any:
    """BGR uint8 crops ``(n, H, W, 3)`` (numpy) -> float tensor ``(n, 3, H, W)`` in [0, 1]."""
    torch = deps.torch()
    t = torch.from_numpy(crops).permute(0, 3, 1, 2)
    return t.to(torch.float32).div_(255.0).contiguous()
