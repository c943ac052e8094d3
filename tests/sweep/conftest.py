"""Shared helpers of the sweep tests: small sweep files and a serial reference sweep."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

from simnet.cli import main

REPO = Path(__file__).resolve().parents[2]
QUICKSTART = REPO / "scenarios" / "quickstart.yaml"
PYTHON = sys.executable

# Four short runs: 2 sharing policies x 2 seeds, 2 simulated seconds, 6 walkers.
SMALL_SWEEP = f"""\
name: small
base: {QUICKSTART}
set:
  duration: 2
  world.n_walkers: 6
grid:
  fusion.policy: [mean, orientation]
seeds: [1, 2]
"""


def write(path: Path, text: str) -> Path:
    """Write ``text`` to ``path`` and return it."""
    path.write_text(text, encoding="utf-8")
    return path


def env_with_repo() -> dict[str, str]:
    """The environment for subprocesses: simnet importable from the repo."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO) + os.pathsep + env.get("PYTHONPATH", "")
    env.pop("DASK_SCHEDULER_ADDRESS", None)
    return env


def free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def simnet_cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess[str]:
    """Run ``python -m simnet.cli ARGS`` in a fresh process."""
    return subprocess.run(
        [PYTHON, "-m", "simnet.cli", *args],
        env=env_with_repo(),
        capture_output=True,
        text=True,
        timeout=timeout,
        check=False,
    )


@pytest.fixture(scope="session")
def small_sweep_file(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The small sweep file (four runs)."""
    return write(tmp_path_factory.mktemp("sweepfile") / "small.yaml", SMALL_SWEEP)


@pytest.fixture(scope="session")
def serial_reference(small_sweep_file: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The small sweep run serially and exported; returns its sweep folder."""
    out = tmp_path_factory.mktemp("serial") / "sweep"
    rc = main(
        ["sweep", str(small_sweep_file), "--workers", "0", "--out", str(out), "--export", "-q"]
    )
    assert rc == 0
    return out
