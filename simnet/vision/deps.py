"""Lazy imports of the vision extra (OpenCV, torch, mediapipe) with one clear error."""

from __future__ import annotations

import importlib
from types import ModuleType

from simnet.errors import InputError

MISSING_EXTRA = "the image path needs the vision extra: pip install 'simnet[vision]' (see README)"
"""Message of the error raised when a vision dependency is not installed."""

_MODULES = {"cv2": "cv2", "torch": "torch", "mediapipe": "mediapipe"}


class VisionExtraMissing(InputError):
    """A package of the ``vision`` extra is not installed.

    Attributes
    ----------
    missing : str
        The module that failed to import.
    """

    def __init__(self, missing: str) -> None:
        self.missing = missing
        super().__init__(MISSING_EXTRA)


def _require(name: str) -> ModuleType:
    try:
        return importlib.import_module(_MODULES[name])
    except ImportError:
        raise VisionExtraMissing(name) from None


def cv2() -> ModuleType:
    """The ``cv2`` module (opencv-python-headless)."""
    return _require("cv2")


def torch() -> ModuleType:
    """The ``torch`` module."""
    return _require("torch")


def mediapipe() -> ModuleType:
    """The ``mediapipe`` module (0.10.14, installed without its declared dependencies)."""
    return _require("mediapipe")


def available(name: str) -> bool:
    """Whether ``name`` (``cv2``, ``torch`` or ``mediapipe``) can be imported."""
    try:
        _require(name)
    except VisionExtraMissing:
        return False
    return True
