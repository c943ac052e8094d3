"""``--out`` never deletes what simnet did not write, and is checked before any work."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

import pytest

from simnet.targets import RUN, claim
from tests.safety.helpers import QUICKSTART, assert_one_line, listing, run_cli

SHORT = ["--set", "duration=1", "--set", "world.n_walkers=3", "-q"]


def _run(out: object, capsys: pytest.CaptureFixture[str], *extra: str) -> tuple[int, list[str]]:
    rc, lines, _ = run_cli(["run", QUICKSTART, "--out", out, *SHORT, *extra], capsys)
    return rc, lines


def _fake_run(folder: Path) -> None:
    folder.mkdir(parents=True)
    (folder / "manifest.json").write_text(json.dumps({"scenario": "old"}))
    (folder / "scenario.yaml").write_text("name: old\n")


def test_an_existing_file_is_left_untouched(tmp_path: Path, capsys) -> None:
    target = tmp_path / "notes.txt"
    target.write_text("my notes\n")
    rc, lines = _run(target, capsys)
    assert rc == 2
    assert_one_line(lines, f"--out: {target}: exists and is a file, not a run folder")
    assert target.read_text() == "my notes\n"
    assert listing(tmp_path) == {"notes.txt"}


def test_a_folder_of_user_files_is_left_untouched(tmp_path: Path, capsys) -> None:
    target = tmp_path / "thesis"
    target.mkdir()
    (target / "chapter1.tex").write_text("\\chapter{One}\n")
    rc, lines = _run(target, capsys)
    assert rc == 2
    assert_one_line(lines, f"--out: {target}: exists and is a folder that is not a run folder")
    assert (target / "chapter1.tex").read_text() == "\\chapter{One}\n"
    assert listing(tmp_path) == {"thesis", "thesis/chapter1.tex"}


@pytest.mark.parametrize("out", [".", ""])
def test_the_current_folder_is_refused(
    out: str, tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    scenario = tmp_path / "mine.yaml"
    scenario.write_text(QUICKSTART.read_text())
    rc, lines, _ = run_cli(["run", scenario, "--out", out, *SHORT], capsys)
    assert rc == 2
    assert_one_line(lines, "--out: .: is the current folder")
    assert listing(tmp_path) == {"mine.yaml"}


def test_a_parent_of_the_current_folder_is_refused(
    tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch
) -> None:
    inner = tmp_path / "a" / "b"
    inner.mkdir(parents=True)
    monkeypatch.chdir(inner)
    rc, lines = _run("..", capsys)
    assert rc == 2
    assert_one_line(lines, "--out: ..: is the current folder or one of its parents")
    assert listing(tmp_path) == {"a", "a/b"}


def test_a_fifo_and_a_link_to_a_device_are_left_untouched(tmp_path: Path, capsys) -> None:
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    rc, lines = _run(fifo, capsys)
    assert rc == 2
    assert_one_line(lines, f"--out: {fifo}: exists and is a FIFO, not a run folder")
    assert stat.S_ISFIFO(fifo.lstat().st_mode)
    link = tmp_path / "null"
    link.symlink_to(os.devnull)  # only inspected, never written
    rc, lines = _run(link, capsys)
    assert rc == 2
    assert_one_line(lines, f"--out: {link}: is a symbolic link")
    assert link.is_symlink() and stat.S_ISCHR(os.stat(link).st_mode)
    assert listing(tmp_path) == {"pipe", "null"}


def test_a_path_under_a_file_is_refused_before_simulating(tmp_path: Path, capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    rc, lines = _run(blocker / "deeper" / "run", capsys)
    assert rc == 2
    assert_one_line(lines, f"--out: {blocker / 'deeper' / 'run'}: is under a file ({blocker})")
    assert listing(tmp_path) == {"file"}


def test_an_earlier_run_is_replaced_only_with_overwrite(tmp_path: Path, capsys) -> None:
    old = tmp_path / "runs" / "old"
    _fake_run(old)
    rc, lines = _run(old, capsys)
    assert rc == 2
    assert_one_line(lines, f"--out: {old}: holds an earlier run folder; pass --overwrite")
    assert json.loads((old / "manifest.json").read_text()) == {"scenario": "old"}
    # with --overwrite it is replaced; the stale temporary folder of a killed run goes too
    stale = tmp_path / "runs" / ".old.tmp-killed"
    stale.mkdir()
    (stale / "truth.parquet").write_bytes(b"partial")
    previous = os.umask(0o022)
    try:
        rc, lines = _run(old, capsys, "--overwrite")
    finally:
        os.umask(previous)
    assert rc == 0, lines
    assert json.loads((old / "manifest.json").read_text())["scenario"] == "quickstart"
    assert stat.S_IMODE(old.stat().st_mode) == 0o755  # the umask, not mkdtemp's 0700
    assert listing(tmp_path / "runs") == {"old"} | {f"old/{p}" for p in listing(old)}


def test_a_concurrent_second_run_into_one_target_is_refused(tmp_path: Path, capsys) -> None:
    target = tmp_path / "shared-run"
    with claim(target, RUN):  # what a first `simnet run --out shared-run` holds while it runs
        rc, lines = _run(target, capsys)
    assert rc == 2
    assert_one_line(lines, f"--out: {target}: another simnet command is writing to it")
    assert listing(tmp_path) == set()  # the lock is removed on release


def test_parents_created_for_a_run_that_fails_before_simulating_are_removed(
    tmp_path: Path, capsys
) -> None:
    # the missing GraphML is found while the engine is built, after the target is claimed
    topology = "network.topology={kind: file, path: nope.graphml, format: graphml}"
    out = tmp_path / "new" / "deep" / "run"
    rc, lines, _ = run_cli(["run", QUICKSTART, "--set", topology, "--out", out], capsys)
    assert rc == 2
    assert_one_line(lines, "quickstart.yaml:39: network.topology.path: nope.graphml:")
    assert listing(tmp_path) == set()


@pytest.mark.parametrize(
    ("command", "kind"),
    [
        (["report", "RUN", "--out", "TARGET"], "report folder"),
        (["render", "RUN", "--out", "TARGET"], "video folder"),
    ],
)
def test_derived_outputs_follow_the_same_rule(
    command: list[str], kind: str, tmp_path: Path, capsys
) -> None:
    run = tmp_path / "run"
    _fake_run(run)
    target = tmp_path / "mine"
    target.mkdir()
    (target / "keep.txt").write_text("keep")
    args = [str(run) if a == "RUN" else str(target) if a == "TARGET" else a for a in command]
    rc, lines, _ = run_cli(args, capsys)
    assert rc == 2
    assert_one_line(lines, f"--out: {target}: exists and is a folder that is not a {kind}")
    assert (target / "keep.txt").read_text() == "keep"


def test_plot_and_eval_do_not_replace_a_file(tmp_path: Path, capsys) -> None:
    sweep = tmp_path / "sweep"
    sweep.mkdir()
    figure = tmp_path / "fig.png"
    figure.write_bytes(b"my figure")
    rc, lines, _ = run_cli(["plot", sweep, "--x", "seed", "--out", figure], capsys)
    assert rc == 2
    assert_one_line(lines, f"--out: {figure}: holds an earlier figure file; pass --overwrite")
    assert figure.read_bytes() == b"my figure"
    table = tmp_path / "scores.csv"
    table.write_text("mine\n")
    rc, lines, _ = run_cli(["eval", tmp_path, tmp_path, "--output", table], capsys)
    assert rc == 2
    assert_one_line(lines, f"--output: {table}: holds an earlier metrics file")
    assert table.read_text() == "mine\n"


def test_a_sweep_folder_must_be_absent_or_a_sweep(tmp_path: Path, capsys) -> None:
    sweep = tmp_path / "s.yaml"
    sweep.write_text(f"base: {QUICKSTART}\nset: {{duration: 1}}\nseeds: 2\n")
    target = tmp_path / "data"
    target.mkdir()
    (target / "results.csv").write_text("mine\n")
    rc, lines, _ = run_cli(["sweep", sweep, "--out", target, "-w", "0", "-q"], capsys)
    assert rc == 2
    assert_one_line(lines, f"--out: {target}: exists and is a folder that is not a sweep folder")
    assert listing(target) == {"results.csv"}


def test_an_unwritable_place_is_found_before_simulating(
    tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch
) -> None:
    import errno

    import simnet.targets

    def read_only(*args: object, **kwargs: object) -> None:
        raise OSError(errno.EROFS, "Read-only file system")

    simulated: list[bool] = []
    monkeypatch.setattr(simnet.targets.tempfile, "TemporaryFile", read_only)
    monkeypatch.setattr("simnet.engine.Simulation.run", lambda *a, **k: simulated.append(True))
    out = tmp_path / "ro" / "run"
    rc, lines = _run(out, capsys)
    assert rc == 2
    assert_one_line(lines, f"--out: {out}: cannot write in {tmp_path} (Read-only file system)")
    assert simulated == [] and listing(tmp_path) == set()
