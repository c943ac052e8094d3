"""Torch modules of the project's re-ID network (see :mod:`simnet.vision.embedders.cnn`).

This module imports torch at the top: import it only through
:func:`simnet.vision.embedders.cnn.build_network`.
"""

from __future__ import annotations

import torch
from torch import nn

from simnet.vision.embedders.cnn import PIXEL_MEAN, PIXEL_STD


class Block(nn.Module):
    """Two 3x3 convolutions with batch norm and a strided 1x1 shortcut."""

    def __init__(self, c_in: int, c_out: int, stride: int) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(c_in, c_out, 3, stride, 1, bias=False)
        self.bn1 = nn.BatchNorm2d(c_out)
        self.conv2 = nn.Conv2d(c_out, c_out, 3, 1, 1, bias=False)
        self.bn2 = nn.BatchNorm2d(c_out)
        self.short = nn.Sequential(
            nn.Conv2d(c_in, c_out, 1, stride, bias=False), nn.BatchNorm2d(c_out)
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = torch.relu(self.bn1(self.conv1(x)))
        return torch.relu(self.bn2(self.conv2(y)) + self.short(x))


class ReidNet(nn.Module):
    """Stem, three residual stages, avg+max pooling, linear embedding with a BN neck.

    Parameters
    ----------
    width : int
        Stem channels ``c``.
    dim : int
        Embedding dimension ``D``.
    n_classes : int
        Training identities for the identity-loss classifier (0: none).
    """

    def __init__(self, width: int, dim: int, n_classes: int = 0) -> None:
        super().__init__()
        c = width
        self.register_buffer("pixel_mean", torch.tensor(PIXEL_MEAN).view(1, 3, 1, 1))
        self.register_buffer("pixel_std", torch.tensor(PIXEL_STD).view(1, 3, 1, 1))
        self.stem = nn.Sequential(
            nn.Conv2d(3, c, 5, 2, 2, bias=False), nn.BatchNorm2d(c), nn.ReLU()
        )
        self.stages = nn.Sequential(
            Block(c, 2 * c, 2), Block(2 * c, 4 * c, 2), Block(4 * c, 8 * c, 2)
        )
        self.fc = nn.Linear(16 * c, dim)
        self.neck = nn.BatchNorm1d(dim)
        self.classifier = nn.Linear(dim, max(n_classes, 1), bias=False)
        self.has_classifier = n_classes > 0

    def embed_pair(self, images: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """``images (n, 3, H, W)`` in [0, 1] -> (pre-BN, post-BN) embeddings ``(n, D)``."""
        x = (images - self.pixel_mean) / self.pixel_std
        x = self.stages(self.stem(x))
        pooled = torch.cat([x.mean(dim=(2, 3)), x.amax(dim=(2, 3))], dim=1)
        raw = self.fc(pooled)
        return raw, self.neck(raw)

    def forward(self, images: torch.Tensor) -> torch.Tensor:
        """Unit-norm embeddings ``(n, D)`` of ``images (n, 3, H, W)`` in [0, 1]."""
        _, neck = self.embed_pair(images)
        return nn.functional.normalize(neck, dim=1)
