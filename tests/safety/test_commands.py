"""Sweeps refuse what cannot run, and every command ends in one line — Ctrl-C included."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import simnet.runner
from tests.safety.helpers import QUICKSTART, REPO, assert_one_line, listing, run_cli

DRONES = QUICKSTART.parent / "drone_swarm.yaml"


def _sweep(tmp_path: Path, body: str) -> Path:
    file = tmp_path / "s.yaml"
    file.write_text(f"base: {QUICKSTART}\n{body}")
    return file


@pytest.mark.parametrize("seeds", ["0", "-1", "[]"])
def test_a_sweep_needs_at_least_one_valid_seed(seeds: str, tmp_path: Path, capsys) -> None:
    rc, lines, _ = run_cli(["sweep", _sweep(tmp_path, f"seeds: {seeds}\n"), "--dry-run"], capsys)
    assert rc == 2
    assert_one_line(lines, "s.yaml:2: seeds: ")


def test_a_huge_grid_is_refused_from_its_size_without_expanding(tmp_path: Path, capsys) -> None:
    axes = "".join(f"  zz{i}: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]\n" for i in range(10))
    start = time.perf_counter()
    rc, lines, _ = run_cli(["sweep", _sweep(tmp_path, f"grid:\n{axes}"), "--dry-run"], capsys)
    assert time.perf_counter() - start < 1.0
    assert rc == 2
    assert_one_line(lines, "s.yaml:2: grid: expands to 1e+10 runs; at most 100000 per sweep file")


def test_a_sweep_where_every_run_fails_exits_non_zero(
    tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch
) -> None:
    def broken(loaded, out, progress=None, sim=None):  # type: ignore[no-untyped-def]
        raise RuntimeError("model exploded")

    monkeypatch.setattr(simnet.runner, "execute", broken)
    sweep = _sweep(tmp_path, "set: {duration: 1}\nseeds: 2\n")
    out = tmp_path / "sw"
    rc, lines, _ = run_cli(["sweep", sweep, "-w", "0", "--out", out, "-q"], capsys)
    assert rc == 1
    assert lines[-1].startswith("simnet: all 2 runs of the sweep failed; first error: ")
    assert "RuntimeError: model exploded" in lines[-1]
    assert not (out / "runs").exists() or not any((out / "runs").iterdir())


def test_a_killed_runs_temp_folder_is_cleaned_on_the_next_sweep(tmp_path: Path, capsys) -> None:
    sweep = _sweep(tmp_path, "set: {duration: 0.5, world.n_walkers: 2}\nseeds: [3]\n")
    out = tmp_path / "sw"
    stale = out / "runs" / ".deadbeef.tmp-x1"
    stale.mkdir(parents=True)
    (out / "results.sqlite").write_bytes(b"")  # an earlier sweep folder
    rc, lines, _ = run_cli(["sweep", sweep, "-w", "0", "--out", out, "-q"], capsys)
    assert rc == 0, lines
    assert not stale.exists()


@pytest.mark.parametrize(
    ("assignment", "message"),
    [
        ("duration=[1", "--set duration: YAML syntax error: expected ',' or ']'"),
        ("duration=!!python/name:os.system", "--set duration: tag 'tag:yaml.org,2002:python/name"),
        ("duration={a: 1, a: 2}", "--set duration: duplicate key 'a'"),
    ],
)
def test_a_bad_set_value_is_one_line(assignment: str, message: str, capsys) -> None:
    rc, lines, _ = run_cli(["validate", QUICKSTART, "--set", assignment], capsys)
    assert rc == 2
    assert_one_line(lines, f"quickstart.yaml: {message}")


def test_set_creates_a_missing_kinded_section_with_the_one_kind_that_fits(tmp_path: Path) -> None:
    from simnet.scenario import load_scenario

    text = QUICKSTART.read_text().replace("    loss: {kind: bernoulli, p: 0.05}\n", "")
    assert "loss" not in text.split("network:")[1].split("tracker:")[0]
    scenario = tmp_path / "q.yaml"
    scenario.write_text(text)
    loss = load_scenario(scenario, ["network.link.loss.p=0.1"]).scenario.network.link.loss
    assert (loss.kind, loss.p) == ("bernoulli", 0.1)


def test_set_with_no_fitting_kind_lists_the_real_kinds(tmp_path: Path, capsys) -> None:
    text = QUICKSTART.read_text().replace("    loss: {kind: bernoulli, p: 0.05}\n", "")
    scenario = tmp_path / "q.yaml"
    scenario.write_text(text)
    rc, lines, _ = run_cli(["validate", scenario, "--set", "network.link.loss.kind=nope"], capsys)
    assert rc == 2
    assert_one_line(
        lines,
        "q.yaml: --set network.link.loss.kind: unknown kind 'nope' (expected one of none, "
        "bernoulli, gilbert_elliott, gilbert_elliott_time, distance)",
    )


def test_switching_kind_drops_the_old_kinds_keys() -> None:
    from simnet.scenario import load_scenario

    base = load_scenario(DRONES).scenario.network.topology
    assert base.kind == "range"
    topo = load_scenario(DRONES, ["network.topology.kind=full"]).scenario.network.topology
    assert topo.kind == "full"


def test_a_bad_torchscript_file_is_one_line(tmp_path: Path) -> None:
    pytest.importorskip("torch")
    import warnings
    import zipfile

    from simnet.errors import InputError
    from simnet.vision.embedders.weights import load_weights

    bad = tmp_path / "net.pt"
    with zipfile.ZipFile(bad, "w") as zf:
        zf.writestr("net/code/__torch__.py", "garbage")
        zf.writestr("net/data.pkl", b"junk")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a torch warning would be an extra line
        with pytest.raises(InputError) as info:
            load_weights(bad)
    line = info.value.one_line()
    assert "\n" not in line
    assert line.startswith("net.pt: cannot load the TorchScript module (")


def test_a_concurrent_run_is_refused_and_ctrl_c_is_one_line_exit_130_writing_nothing(
    tmp_path: Path, capsys
) -> None:
    code = "from simnet.cli import main; import sys; sys.exit(main())"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    out = tmp_path / "run"
    proc = subprocess.Popen(
        [sys.executable, "-c", code, "run", str(QUICKSTART), "--out", str(out), "-q"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path,
    )  # fmt: skip
    lock = tmp_path / ".run.lock"
    deadline = time.monotonic() + 60
    while not lock.exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)  # the lock appears once the run has claimed its folder
    assert lock.exists()
    # a second run into the same target while the first one runs is refused
    capsys.readouterr()
    second = run_cli(["run", QUICKSTART, "--out", out, "-q"], capsys)
    assert second[0] == 2
    assert_one_line(second[1], f"--out: {out}: another simnet command is writing to it")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert err.splitlines() == ["simnet: interrupted; nothing written"]
    assert listing(tmp_path) == set()


def test_a_section_given_whole_without_kind_gets_the_one_that_fits() -> None:
    from simnet.errors import InputError
    from simnet.scenario import load_scenario

    sc = load_scenario(QUICKSTART, ["world={n_walkers: 3}", "network.link.loss={p: 0.25}"])
    assert (sc.scenario.world.kind, sc.scenario.world.n_walkers) == ("walkers", 3)
    assert (sc.scenario.network.link.loss.kind, sc.scenario.network.link.loss.p) == (
        "bernoulli",
        0.25,
    )
    with pytest.raises(InputError) as info:  # {r: 0.5} alone fits no kind
        load_scenario(QUICKSTART, ["network.link.loss={r: 0.5}"])
    assert info.value.one_line() == (
        "quickstart.yaml: --set network.link.loss: needs a kind: one of none, bernoulli, "
        "gilbert_elliott, gilbert_elliott_time, distance"
    )


BATTERY = [
    ["run", "DIR"],
    ["run", "BIN"],
    ["run", "LIST"],
    ["run", "Q", "--seed", "abc"],
    ["run", "Q", "--seed", "-3"],
    ["run", "Q", "--set", "nokey"],
    ["run", "Q", "--set", "sensors[99].id=x"],
    ["run", "Q", "--set", "sensors[a]=1"],
    ["run", "Q", "--set", "=1"],
    ["run", "Q", "--set", "duration.x=1"],
    ["run", "Q", "--set", "sensors=[]"],
    ["run", "Q", "--set", "world=5"],
    ["run", "Q", "--set", "tracker.id=nope"],
    ["run", "Q", "--set", "network.topology.kind=file"],
    ["run", "DIR/missing.yaml"],
    ["validate", "FIFO"],
    ["sweep", "SWFIFO", "--dry-run"],
    ["sweep", "Q", "--dry-run"],
    ["report", "DIR/missing"],
    ["report", "Q"],
    ["render", "DIR/missing"],
    ["plot", "DIR/missing", "--x", "seed"],
    ["eval", "DIR/missing", "DIR/missing"],
    ["eval", "DIR", "DIR", "--iou", "2"],
    ["eval", "DIR", "DIR", "--output", "DIR/x.txt"],
    ["embedder", "train", "DIR", "--out", "DIR/w.bin"],
    ["study", "paper", "--out", "Q"],
]


@pytest.mark.parametrize("command", BATTERY, ids=[" ".join(c) for c in BATTERY])
def test_every_command_ends_bad_input_in_one_line(
    command: list[str], tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch
) -> None:
    work = tmp_path / "w"
    work.mkdir()
    monkeypatch.chdir(work)
    (work / "q.yaml").write_text(QUICKSTART.read_text())
    (work / "bin.yaml").write_bytes(bytes(range(256)))
    (work / "list.yaml").write_text("- 1\n- 2\n")
    os.mkfifo(work / "pipe.yaml")
    (work / "swfifo.yaml").write_text("base: pipe.yaml\n")
    names = {"Q": "q.yaml", "BIN": "bin.yaml", "LIST": "list.yaml", "FIFO": "pipe.yaml"}
    names["SWFIFO"] = "swfifo.yaml"
    args = [names.get(a, a.replace("DIR", str(work))) for a in command]
    before = listing(tmp_path)
    rc, lines, elapsed = run_cli(args, capsys)
    assert rc == 2
    assert len(lines) == 1 and "Traceback" not in lines[0], lines
    assert listing(tmp_path) == before
    assert elapsed < 5.0
