"""The training loop: identity (cross-entropy) plus batch-hard triplet loss, Adam, cosine LR.

Reproducible for a given ``numpy.random.Generator``: the network is initialized inside
``torch.random.fork_rng`` with a seed drawn from it (the process's global torch RNG is left
as it was), batches are drawn by it, and augmentation uses a ``torch.Generator`` seeded
from it. Results are bit-identical for the same seed and thread count.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from simnet.vision import deps
from simnet.vision.embedders.cnn import CnnConfig, build_network, to_tensor
from simnet.vision.training.augment import AugmentConfig
from simnet.vision.training.bank import CropBank
from simnet.vision.training.sampler import PKSampler


@dataclass(frozen=True)
class TrainConfig:
    """Optimisation settings.

    Attributes
    ----------
    steps : int
        Optimiser steps (batches).
    p, k : int
        Identities per batch and crops per identity.
    lr : float
        Peak learning rate of Adam (linear warm-up, then cosine decay to 1 % of it).
    warmup : int
        Warm-up steps.
    weight_decay : float
        L2 weight decay.
    margin : float
        Triplet margin (on pre-BN embeddings).
    label_smoothing : float
        Of the identity loss.
    triplet_weight, id_weight : float
        Loss weights.
    augment : AugmentConfig
    """

    steps: int = 2000
    p: int = 8
    k: int = 4
    lr: float = 1e-3
    warmup: int = 100
    weight_decay: float = 5e-4
    margin: float = 0.3
    label_smoothing: float = 0.1
    triplet_weight: float = 1.0
    id_weight: float = 1.0
    augment: AugmentConfig = field(default_factory=AugmentConfig)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-able form (stored in the checkpoint's metadata)."""
        return asdict(self)


@dataclass
class TrainResult:
    """A trained network and its loss history.

    Attributes
    ----------
    module : torch.nn.Module
        In eval mode.
    config : CnnConfig
    losses : ndarray, shape (steps, 3)
        Per step: total, identity and triplet loss.
    seconds : float
        Wall time of the loop.
    """

    module: Any
    config: CnnConfig
    losses: np.ndarray
    seconds: float


def learning_rate(step: int, cfg: TrainConfig) -> float:
    """Learning rate at ``step`` (0-based): linear warm-up, then cosine to 1 % of ``lr``."""
    if step < cfg.warmup:
        return cfg.lr * (step + 1) / cfg.warmup
    span = max(cfg.steps - cfg.warmup, 1)
    t = (step - cfg.warmup) / span
    return cfg.lr * (0.01 + 0.99 * 0.5 * (1.0 + math.cos(math.pi * t)))


def train_embedder(
    bank: CropBank,
    net: CnnConfig,
    cfg: TrainConfig,
    rng: np.random.Generator,
    log: Callable[[int, np.ndarray], None] | None = None,
) -> TrainResult:
    """Train the project's CNN on a crop bank.

    Parameters
    ----------
    bank : CropBank
        Crops of size ``net.input_size`` with labels.
    net : CnnConfig
        Architecture; ``n_classes`` is set from the bank.
    cfg : TrainConfig
    rng : numpy.random.Generator
        All randomness (initialization seed, batches, augmentation seed).
    log : callable, optional
        ``log(step, losses)`` after each step (``losses`` = total, identity, triplet).

    Returns
    -------
    TrainResult
    """
    torch = deps.torch()
    from simnet.vision.training.augment import augment
    from simnet.vision.training.losses import batch_hard_triplet

    h, w = bank.crops.shape[1:3]
    if (w, h) != tuple(net.input_size):
        raise ValueError(f"bank crops are {(w, h)} px, the network expects {net.input_size}")
    net = CnnConfig(net.width, net.dim, net.input_size, bank.n_classes)
    seed = int(rng.integers(2**62))
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(seed)
        module = build_network(net)
    gen = torch.Generator().manual_seed(int(rng.integers(2**62)))
    sampler = PKSampler(bank.labels, cfg.p, cfg.k, rng)
    opt = torch.optim.Adam(module.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    ce = torch.nn.CrossEntropyLoss(label_smoothing=cfg.label_smoothing)
    losses = np.zeros((cfg.steps, 3))
    start = time.perf_counter()
    module.train()
    for step in range(cfg.steps):
        for group in opt.param_groups:
            group["lr"] = learning_rate(step, cfg)
        idx = sampler.batch()
        images = augment(to_tensor(bank.crops[idx]), cfg.augment, gen)
        labels = torch.from_numpy(bank.labels[idx])
        raw, neck = module.embed_pair(images)
        id_loss = ce(module.classifier(neck), labels)
        tri_loss = batch_hard_triplet(raw, labels, cfg.margin)
        loss = cfg.id_weight * id_loss + cfg.triplet_weight * tri_loss
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        losses[step] = (loss.item(), id_loss.item(), tri_loss.item())
        if log is not None:
            log(step, losses[step])
    module.eval()
    return TrainResult(module, net, losses, time.perf_counter() - start)
