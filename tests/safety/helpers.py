"""Running the CLI in-process and checking the one-line error contract."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from simnet.cli import main

REPO = Path(__file__).resolve().parents[2]
SCENARIOS = REPO / "scenarios"
SCENARIO_FILES = sorted(SCENARIOS.glob("*.yaml"))
SWEEP_FILES = sorted((SCENARIOS / "sweeps").glob("*.yaml"))
QUICKSTART = SCENARIOS / "quickstart.yaml"


def listing(folder: Path) -> set[str]:
    """Every path under ``folder`` (hidden ones included), relative."""
    out = set()
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            out.add(os.path.relpath(os.path.join(root, name), folder))
    return out


def run_cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, list[str], float]:
    """``simnet ARGS`` in this process: (exit status, stderr lines, wall seconds)."""
    capsys.readouterr()
    start = time.perf_counter()
    rc = main([str(a) for a in args])
    elapsed = time.perf_counter() - start
    err = capsys.readouterr().err
    return rc, err.splitlines(), elapsed


def assert_one_line(lines: list[str], prefix: str) -> str:
    """Exactly one stderr line, starting with ``prefix``, with no traceback."""
    assert len(lines) == 1, lines
    line = lines[0]
    assert "Traceback" not in line
    assert line.startswith(prefix), (line, prefix)
    return line
