"""Data augmentation of crop batches (torch; imported only when training).

Per sample, independently: horizontal flip; a random shift by up to ``shift`` of the crop
size (zero padding); brightness and contrast scaled by ``1 ± jitter``; and with probability
``erase_p`` a random rectangle (2-25 % of the area, aspect 0.3-3.3) filled with noise
("random erasing", Zhong et al., 2020). All draws come from the given ``torch.Generator``.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class AugmentConfig:
    """Augmentation strengths (0 disables each)."""

    flip: bool = True
    shift: float = 0.08
    jitter: float = 0.2
    erase_p: float = 0.5


def _shift(x: torch.Tensor, frac: float, gen: torch.Generator) -> torch.Tensor:
    n, _, h, w = x.shape
    max_dy, max_dx = round(frac * h), round(frac * w)
    if max_dx == 0 and max_dy == 0:
        return x
    pad = torch.nn.functional.pad(x, (max_dx, max_dx, max_dy, max_dy))
    dy = torch.randint(0, 2 * max_dy + 1, (n,), generator=gen)
    dx = torch.randint(0, 2 * max_dx + 1, (n,), generator=gen)
    return torch.stack([pad[i, :, dy[i] : dy[i] + h, dx[i] : dx[i] + w] for i in range(n)])


def _erase(x: torch.Tensor, p: float, gen: torch.Generator) -> torch.Tensor:
    n, c, h, w = x.shape
    x = x.clone()
    hit = torch.rand(n, generator=gen) < p
    area = torch.empty(n).uniform_(0.02, 0.25, generator=gen) * h * w
    log_r = torch.empty(n).uniform_(-1.2, 1.2, generator=gen)
    eh = (area * log_r.exp()).sqrt().round().clamp(1, h).long()
    ew = (area / log_r.exp()).sqrt().round().clamp(1, w).long()
    for i in torch.nonzero(hit).flatten().tolist():
        y0 = int(torch.randint(0, h - int(eh[i]) + 1, (1,), generator=gen))
        x0 = int(torch.randint(0, w - int(ew[i]) + 1, (1,), generator=gen))
        patch = torch.rand(c, int(eh[i]), int(ew[i]), generator=gen)
        x[i, :, y0 : y0 + int(eh[i]), x0 : x0 + int(ew[i])] = patch
    return x


def augment(x: torch.Tensor, cfg: AugmentConfig, gen: torch.Generator) -> torch.Tensor:
    """Augmented copy of a batch ``(n, 3, H, W)`` of images in [0, 1]."""
    n = x.shape[0]
    if cfg.flip:
        flip = (torch.rand(n, generator=gen) < 0.5).view(n, 1, 1, 1)
        x = torch.where(flip, x.flip(3), x)
    if cfg.shift > 0:
        x = _shift(x, cfg.shift, gen)
    if cfg.jitter > 0:
        b = 1.0 + (torch.rand(n, 1, 1, 1, generator=gen) * 2 - 1) * cfg.jitter
        c = 1.0 + (torch.rand(n, 1, 1, 1, generator=gen) * 2 - 1) * cfg.jitter
        mean = x.mean(dim=(1, 2, 3), keepdim=True)
        x = ((x - mean) * c + mean * b).clamp(0.0, 1.0)
    if cfg.erase_p > 0:
        x = _erase(x, cfg.erase_p, gen)
    return x
