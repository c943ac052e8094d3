"""P x K batches: ``P`` identities with ``K`` crops each (what a batch-hard triplet loss needs)."""

from __future__ import annotations

import numpy as np


class PKSampler:
    """Draws batches of ``p`` identities x ``k`` samples from labels.

    Identities with at least two samples are eligible (a positive pair must exist);
    identities with fewer than ``k`` samples are drawn with replacement.

    Parameters
    ----------
    labels : ndarray, shape (n,), int
    p, k : int
        Identities per batch and samples per identity.
    rng : numpy.random.Generator
    """

    def __init__(self, labels: np.ndarray, p: int, k: int, rng: np.random.Generator) -> None:
        labels = np.asarray(labels).reshape(-1)
        order = np.argsort(labels, kind="stable")
        _uniq, starts, counts = np.unique(labels[order], return_index=True, return_counts=True)
        ok = counts >= 2
        if ok.sum() < 2:
            raise ValueError("need at least two identities with two or more samples")
        self._groups = [order[s : s + c] for s, c, g in zip(starts, counts, ok, strict=True) if g]
        self.p = min(int(p), len(self._groups))
        self.k = int(k)
        self.rng = rng

    def batch(self) -> np.ndarray:
        """Sample indices, shape ``(p * k,)``, grouped by identity."""
        chosen = self.rng.choice(len(self._groups), self.p, replace=False)
        parts = []
        for g in chosen:
            members = self._groups[g]
            parts.append(self.rng.choice(members, self.k, replace=len(members) < self.k))
        return np.concatenate(parts)
