"""Fixtures of the image-path tests.

The vision extra (torch, opencv-python-headless, mediapipe) is installed in CI, so these tests
use it directly; on a machine without it they are skipped, except under ``CI=true`` where a
missing extra is a failure.
"""

from __future__ import annotations

import importlib
import os
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import find_data_root


def _need(*modules: str) -> None:
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError as exc:
            if os.environ.get("CI", "").lower() == "true":
                pytest.fail(f"the vision extra is required in CI: {exc}")
            pytest.skip(f"vision extra not installed ({name})")


@pytest.fixture(scope="session")
def cv2_mod():
    """The cv2 module (skip outside CI when missing)."""
    _need("cv2")
    return importlib.import_module("cv2")


@pytest.fixture(scope="session")
def torch_mod():
    """The torch module, limited to one thread (skip outside CI when missing)."""
    _need("cv2", "torch")
    torch = importlib.import_module("torch")
    torch.set_num_threads(1)
    return torch


@pytest.fixture(scope="session")
def mediapipe_mod():
    """The mediapipe module (skip outside CI when missing)."""
    _need("cv2", "mediapipe")
    return importlib.import_module("mediapipe")


@pytest.fixture(scope="session")
def mot15_dir() -> Path:
    """MOT15 under the data root; skips when absent, fails under CI=true."""
    root = find_data_root()
    if root is None or not (root / "mot15").is_dir():
        msg = f"data root not found (SIMNET_DATA={os.environ.get('SIMNET_DATA')!r})"
        if os.environ.get("CI", "").lower() == "true":
            pytest.fail(msg)
        pytest.skip(msg)
    return root / "mot15"


@pytest.fixture(scope="session")
def tud_bank(mot15_dir: Path, cv2_mod):
    """Crops 32 x 64 of TUD-Campus ground truth (every frame), for embedder tests."""
    from simnet.vision.training.bank import collect_crops

    return collect_crops([mot15_dir / "TUD-Campus"], (32, 64))


def rng(seed: int = 0) -> np.random.Generator:
    return np.random.default_rng(seed)
