"""The CLI module imports without the vision extra and fails cleanly when it is needed."""

from __future__ import annotations

import importlib
import sys

import pytest

from simnet.vision.deps import MISSING_EXTRA

HEAVY = ("torch", "cv2", "mediapipe")
LIGHT_MODULES = (
    "simnet.cli_vision",
    "simnet.vision",
    "simnet.vision.cache",
    "simnet.vision.crops",
    "simnet.vision.frames",
    "simnet.vision.pose",
    "simnet.vision.embedders.factory",
    "simnet.vision.embedders.cnn",
    "simnet.vision.render.video",
    "simnet.vision.study",
)


@pytest.fixture
def no_extra(monkeypatch: pytest.MonkeyPatch):
    """Make torch, cv2 and mediapipe unimportable; forget every simnet.vision module."""
    for name in HEAVY:
        monkeypatch.setitem(sys.modules, name, None)
    for name in list(sys.modules):
        if name.startswith(("simnet.vision", "simnet.cli")):
            monkeypatch.delitem(sys.modules, name)
    yield


def test_light_modules_import_without_extra(no_extra) -> None:
    for name in LIGHT_MODULES:
        importlib.import_module(name)
    cli_vision = importlib.import_module("simnet.cli_vision")
    assert set(cli_vision.COMMANDS) == {"embedder", "features", "render"}


@pytest.mark.parametrize(
    "argv",
    [
        ["features", "extract", "some/sequence"],
        ["embedder", "train", "some/sequence", "--out", "w.pt"],
        ["render", "some/run"],
    ],
)
def test_commands_without_extra_exit_2_with_one_line(no_extra, capsys, argv) -> None:
    cli = importlib.import_module("simnet.cli")
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err == MISSING_EXTRA
