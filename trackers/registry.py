"""String-id registry of trackers (Gymnasium style): ``make_tracker("sort", **params)``.

Trackers run in one of two frames: ``image`` (boxes in pixels, the default) or ``ground``
(positions in metres on the ground plane, from the camera's estimated pose). A tracker id
names the method; its ground-frame variant is registered under the same id with
:func:`register_ground_tracker` and built with ``make_tracker(id, frame="ground")``.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable
from typing import Any

import numpy as np

from trackers.base import Tracker

_REGISTRY: dict[str, Callable[..., Tracker]] = {}
_GROUND: dict[str, Callable[..., Tracker]] = {}
_PRESETS: dict[str, tuple[str, dict[str, Any]]] = {}
_LOADED = False
FRAMES: tuple[str, ...] = ("image", "ground")


def register_tracker(name: str) -> Callable[[type[Tracker]], type[Tracker]]:
    """Class decorator registering a tracker under ``name``."""

    def deco(cls: type[Tracker]) -> type[Tracker]:
        if name in _REGISTRY and _REGISTRY[name] is not cls:
            raise ValueError(f"tracker id {name!r} registered twice")
        _REGISTRY[name] = cls
        return cls

    return deco


def register_ground_tracker(name: str) -> Callable[[type[Tracker]], type[Tracker]]:
    """Class decorator registering the ground-frame variant of tracker ``name``."""

    def deco(cls: type[Tracker]) -> type[Tracker]:
        if name in _GROUND and _GROUND[name] is not cls:
            raise ValueError(f"ground tracker id {name!r} registered twice")
        _GROUND[name] = cls
        return cls

    return deco


def register_preset(name: str, base: str, params: dict[str, Any]) -> None:
    """Register ``name`` as ``base`` with fixed default ``params`` (user params override)."""
    _PRESETS[name] = (base, dict(params))


def _load_builtin() -> None:
    global _LOADED
    if _LOADED:
        return
    _LOADED = True
    import importlib

    for mod in (
        "trackers.null",
        "trackers.sort",
        "trackers.appearance",
        "trackers.rbpf",
        "trackers.ground_variants",
    ):
        try:
            importlib.import_module(mod)
        except ModuleNotFoundError as exc:  # a tracker module not written yet
            if exc.name != mod:
                raise


def available_trackers() -> list[str]:
    """Sorted ids of every registered tracker and preset."""
    _load_builtin()
    return sorted(set(_REGISTRY) | set(_PRESETS))


def ground_trackers() -> list[str]:
    """Sorted ids (presets included) that have a ground-frame variant."""
    _load_builtin()
    return sorted(set(_GROUND) | {p for p, (base, _) in _PRESETS.items() if base in _GROUND})


def _table(frame: str) -> dict[str, Callable[..., Tracker]]:
    if frame not in FRAMES:
        raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")
    return _REGISTRY if frame == "image" else _GROUND


def tracker_parameters(name: str, frame: str = "image") -> dict[str, Any]:
    """Parameters the tracker ``name`` accepts, with their defaults (preset values applied)."""
    _load_builtin()
    preset: dict[str, Any] = {}
    if name in _PRESETS:
        name, preset = _PRESETS[name]
    table = _table(frame)
    if name not in table:
        raise KeyError(name)
    sig = inspect.signature(table[name])
    out = {
        p.name: (None if p.default is inspect.Parameter.empty else p.default)
        for p in sig.parameters.values()
        if p.name != "rng" and p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)
    }
    out.update(preset)
    return out


def make_tracker(
    name: str,
    params: dict[str, Any] | None = None,
    rng: np.random.Generator | None = None,
    frame: str = "image",
) -> Tracker:
    """Build a registered tracker, in the ``image`` or the ``ground`` frame.

    Raises
    ------
    KeyError
        If ``name`` is not registered (in that frame).
    TypeError
        If ``params`` holds a parameter the tracker does not declare.
    """
    _load_builtin()
    params = dict(params or {})
    if name in _PRESETS:
        base, preset = _PRESETS[name]
        params = {**preset, **params}
        name = base
    table = _table(frame)
    if name not in table:
        raise KeyError(name)
    return table[name](rng=rng, **params)
