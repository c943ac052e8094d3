"""Shared fixtures: the data root (SIMNET_DATA, default ../shared/data)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]


def find_data_root() -> Path | None:
    """The data root: ``$SIMNET_DATA`` if set, else ``<repo>/../shared/data`` if present."""
    env = os.environ.get("SIMNET_DATA")
    if env:
        return Path(env)
    default = REPO.parent / "shared" / "data"
    return default if default.is_dir() else None


@pytest.fixture(scope="session")
def data_root() -> Path:
    """Path to the data root; skips when absent, but fails under CI=true."""
    root = find_data_root()
    if root is None or not (root / "mot15").is_dir():
        msg = f"data root not found (SIMNET_DATA={os.environ.get('SIMNET_DATA')!r})"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(msg)
        pytest.skip(msg)
    return root


@pytest.fixture(scope="session")
def mot15(data_root: Path) -> Path:
    """Path to the MOT15 training sequences."""
    return data_root / "mot15"
