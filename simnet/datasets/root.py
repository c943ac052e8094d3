"""Where datasets live: the data root and paths under it.

The data root is, in order of precedence:

1. the scenario's ``world.root`` (``$VARS`` and ``~`` expanded; a relative path resolves
   against the scenario file's folder);
2. the environment variable ``SIMNET_DATA``;
3. ``<repo>/../shared/data`` (beside the source checkout).

Scenarios then name a dataset by a path under the root, e.g. ``sequence: mot15/TUD-Stadtmitte``.
"""

from __future__ import annotations

import os
from pathlib import Path

from simnet.errors import InputError

REPO = Path(__file__).resolve().parents[2]
ENV_VAR = "SIMNET_DATA"


def default_data_root() -> Path:
    """``$SIMNET_DATA`` if set, else ``<repo>/../shared/data``."""
    env = os.environ.get(ENV_VAR)
    return Path(env) if env else REPO.parent / "shared" / "data"


def data_root(root: str | None, base_dir: Path, key: str = "world.root") -> Path:
    """The data root of a scenario (see the module docstring).

    Raises
    ------
    InputError
        If ``root`` names an environment variable that is not set.
    """
    if root is None:
        return default_data_root()
    text = os.path.expanduser(os.path.expandvars(root))
    if "$" in text:
        raise InputError(f"environment variable in {root!r} is not set", key=key)
    path = Path(text)
    return path if path.is_absolute() else Path(base_dir) / path


def resolve(root: Path, relative: str, key: str = "world.sequence") -> Path:
    """``root / relative``, which must exist.

    Raises
    ------
    InputError
        If the path does not exist (the message names the data root in use).
    """
    path = Path(os.path.expandvars(relative))
    path = path if path.is_absolute() else root / path
    if not path.exists():
        raise InputError(
            f"{path} does not exist (data root {root}; set world.root or ${ENV_VAR})", key=key
        )
    return path
