"""Metric-learning losses (torch; imported only when training)."""

from __future__ import annotations

import torch


def pairwise_distances(x: torch.Tensor) -> torch.Tensor:
    """Euclidean distances ``(n, n)`` between rows of ``x (n, D)`` (gradient-safe at 0)."""
    sq = (x * x).sum(dim=1)
    d2 = (sq[:, None] + sq[None, :] - 2.0 * x @ x.T).clamp_min(1e-12)
    return d2.sqrt()


def batch_hard_triplet(features: torch.Tensor, labels: torch.Tensor, margin: float) -> torch.Tensor:
    """Batch-hard triplet loss (Hermans et al., 2017).

    For each anchor, the farthest sample of the same identity and the closest of another:
    ``mean(relu(d(a, p_hard) - d(a, n_hard) + margin))``.

    Parameters
    ----------
    features : Tensor, shape (n, D)
    labels : Tensor, shape (n,), int64
    margin : float

    Returns
    -------
    Tensor, scalar
    """
    d = pairwise_distances(features)
    same = labels[:, None] == labels[None, :]
    eye = torch.eye(len(labels), dtype=torch.bool, device=features.device)
    pos = torch.where(same & ~eye, d, torch.zeros_like(d)).amax(dim=1)
    neg = torch.where(~same, d, torch.full_like(d, float("inf"))).amin(dim=1)
    return torch.relu(pos - neg + margin).mean()
