"""Per-component random streams.

Each component draws from its own generator seeded by ``(seed, stable_hash(name))``,
so adding a component never shifts the streams of the others.
"""

from __future__ import annotations

import hashlib

import numpy as np


def stable_hash(name: str) -> int:
    """A 64-bit hash of ``name`` that is the same in every process and on every machine."""
    return int.from_bytes(hashlib.blake2b(name.encode("utf-8"), digest_size=8).digest(), "little")


def component_rng(seed: int, name: str) -> np.random.Generator:
    """The generator of component ``name`` in a run with ``seed``."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, stable_hash(name)])))


class RngFactory:
    """Hands out one generator per component name, each at most once."""

    def __init__(self, seed: int) -> None:
        self.seed = int(seed)
        self._issued: set[str] = set()

    def __call__(self, name: str) -> np.random.Generator:
        if name in self._issued:
            raise ValueError(f"random stream {name!r} requested twice")
        self._issued.add(name)
        return component_rng(self.seed, name)
