"""Run keys: a stable name for one fully resolved scenario under one simnet version.

A key is the first 16 hex digits of the SHA-256 of::

    "simnet <version>\\n" + canonical JSON of the resolved scenario

where the canonical JSON has sorted keys, no whitespace and ``repr`` floats, so the key
does not depend on the order keys were written in, on the process, on ``PYTHONHASHSEED``
or on the machine. Two runs share a key exactly when their resolved scenarios are equal,
which is what lets a rerun of a sweep skip the runs it already finished.
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

import yaml

KEY_LENGTH = 16  # hex digits (64 bits)


@cache
def simnet_version() -> str:
    """The simnet package version.

    The installed distribution's version if simnet is installed, else the ``version``
    of the ``pyproject.toml`` of the source tree it is imported from, else
    ``"0+unknown"``.
    """
    try:
        return metadata.version("simnet")
    except metadata.PackageNotFoundError:
        pass
    pyproject = Path(__file__).resolve().parents[2] / "pyproject.toml"
    try:
        project = tomllib.loads(pyproject.read_text(encoding="utf-8")).get("project", {})
    except (OSError, tomllib.TOMLDecodeError):
        return "0+unknown"
    if project.get("name") == "simnet" and isinstance(project.get("version"), str):
        return project["version"]
    return "0+unknown"


def canonical_json(data: Any) -> str:
    """JSON text with sorted keys and no whitespace (floats as their shortest ``repr``)."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


def key_of_data(data: dict[str, Any], version: str | None = None) -> str:
    """The run key of resolved scenario data (a plain mapping, as ``model_dump`` gives it).

    Parameters
    ----------
    data : dict
        The resolved scenario (every default filled in).
    version : str, optional
        Package version to key with; default :func:`simnet_version`.

    Returns
    -------
    str
        ``KEY_LENGTH`` lower-case hex digits.
    """
    text = f"simnet {version or simnet_version()}\n{canonical_json(data)}"
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:KEY_LENGTH]


def key_of_yaml(resolved_yaml: str, version: str | None = None) -> str:
    """The run key of a resolved scenario given as YAML text (``Scenario.resolved_yaml()``)."""
    return key_of_data(yaml.safe_load(resolved_yaml), version)
