"""Expansion of sweep files: exact runs and keys, stable keys, located errors."""

from __future__ import annotations

import hashlib
import json
import subprocess
from pathlib import Path

import pytest
import yaml

from simnet.cli import main
from simnet.errors import InputError
from simnet.scenario import load_scenario
from simnet.sweep.expand import expand_sweep
from simnet.sweep.keys import key_of_yaml, simnet_version
from tests.sweep.conftest import PYTHON, QUICKSTART, env_with_repo, write

GRID_ZIP = f"""\
base: {QUICKSTART}
set:
  duration: 2
grid:
  fusion.policy: [mean, orientation]
  network.link.loss.p: [0.0, 0.1, 0.3]
zip:
  - fusion.period_frames: [5, 20]
    network.link.latency: [0.01, 0.1]
seeds: [3, 4]
"""


def expected_key(overrides: list[str]) -> str:
    """The documented key formula, computed independently of the sweep code."""
    data = load_scenario(QUICKSTART, overrides).scenario.model_dump(mode="json")
    canonical = json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=False)
    text = f"simnet {simnet_version()}\n{canonical}"
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def test_grid_zip_seeds_give_exactly_the_expected_runs_and_keys(tmp_path: Path) -> None:
    plan = expand_sweep(write(tmp_path / "g.yaml", GRID_ZIP))
    expected = []
    for policy in ("mean", "orientation"):
        for p in (0.0, 0.1, 0.3):
            for period, latency in ((5, 0.01), (20, 0.1)):
                for seed in (3, 4):
                    expected.append((policy, p, period, latency, seed))
    assert len(plan.runs) == 24
    assert plan.axes == [
        "fusion.policy",
        "network.link.loss.p",
        "fusion.period_frames",
        "network.link.latency",
    ]
    got = [(*(r.params[a] for a in plan.axes), r.seed) for r in plan.runs]
    assert got == expected
    assert [r.index for r in plan.runs] == list(range(24))
    for run, (policy, p, period, latency, seed) in zip(plan.runs, expected, strict=True):
        overrides = [
            "duration=2",
            f"fusion.policy={policy}",
            f"network.link.loss.p={p}",
            f"fusion.period_frames={period}",
            f"network.link.latency={latency}",
            f"seed={seed}",
        ]
        assert run.key == expected_key(overrides)
        assert key_of_yaml(run.scenario_yaml) == run.key
    assert len({r.key for r in plan.runs}) == 24


def test_variants_and_seed_ranges(tmp_path: Path) -> None:
    text = f"""\
base: {QUICKSTART}
grid:
  fusion.policy: [mean, none]
seeds: {{start: 10, count: 2}}
variants:
  ring: {{network.topology.kind: ring}}
  full: {{network.topology: {{kind: full}}}}
"""
    plan = expand_sweep(write(tmp_path / "v.yaml", text))
    got = [(r.variant, r.params["fusion.policy"], r.seed) for r in plan.runs]
    assert got == [
        (v, pol, s) for v in ("ring", "full") for pol in ("mean", "none") for s in (10, 11)
    ]
    kinds = [yaml.safe_load(r.scenario_yaml)["network"]["topology"]["kind"] for r in plan.runs]
    assert kinds == ["ring"] * 4 + ["full"] * 4


def test_no_seeds_keeps_the_base_seed(tmp_path: Path) -> None:
    plan = expand_sweep(
        write(tmp_path / "s.yaml", f"base: {QUICKSTART}\ngrid: {{duration: [1, 2]}}\n")
    )
    assert [r.seed for r in plan.runs] == [7, 7]  # quickstart's seed
    assert [r.params["duration"] for r in plan.runs] == [1, 2]


def test_keys_are_stable_across_processes_and_hash_seeds(tmp_path: Path) -> None:
    sweep = write(tmp_path / "g.yaml", GRID_ZIP)
    here = [r.key for r in expand_sweep(sweep).runs]
    code = (
        "import json, sys; from simnet.sweep.expand import expand_sweep; "
        "print(json.dumps([r.key for r in expand_sweep(sys.argv[1]).runs]))"
    )
    for hash_seed in ("0", "4242"):
        env = env_with_repo() | {"PYTHONHASHSEED": hash_seed}
        proc = subprocess.run(
            [PYTHON, "-c", code, str(sweep)], env=env, capture_output=True, text=True,
            timeout=120, check=True,
        )  # fmt: skip
        assert json.loads(proc.stdout) == here


def test_key_order_in_the_file_does_not_change_keys(tmp_path: Path) -> None:
    a = write(tmp_path / "a.yaml", f"base: {QUICKSTART}\nset: {{duration: 2, seed: 5}}\n")
    b = write(tmp_path / "b.yaml", f"set: {{seed: 5, duration: 2.0}}\nbase: {QUICKSTART}\n")
    assert expand_sweep(a).runs[0].key == expand_sweep(b).runs[0].key


@pytest.mark.parametrize(
    ("body", "line", "key", "message"),
    [
        (
            "grid:\n  network.link.los.p: [0.1]\n",
            3,
            "network.link.los.p",
            "network.link.los: unknown key (did you mean 'loss'?)",
        ),
        (
            "grid:\n  fusion.policy:\n    - mean\n    - bogus\n",
            5,
            "fusion.policy",
            "(got 'bogus')",
        ),
        ("zip:\n  - {fusion.polcy: [mean]}\n", 3, "fusion.polcy", "did you mean 'policy'?"),
        ("grid:\n  sensors[5].camera.fps: [5]\n", 3, "sensors[5].camera.fps", "no item sensors[5]"),
        (
            "variants:\n  a:\n    network.link.latency: -1\n",
            4,
            "network.link.latency",
            "must be greater than or equal to 0",
        ),
    ],
)
def test_a_bad_axis_names_the_key_and_the_sweep_file_line(
    tmp_path: Path, body: str, line: int, key: str, message: str
) -> None:
    sweep = write(tmp_path / "bad.yaml", f"base: {QUICKSTART}\n{body}")
    with pytest.raises(InputError) as info:
        expand_sweep(sweep)
    err = info.value
    assert (Path(err.file).name, err.line, err.key) == ("bad.yaml", line, key)
    assert message in err.message


@pytest.mark.parametrize(
    ("body", "line", "fragment"),
    [
        ("bogus: 1\n", 2, "bogus: unknown key"),
        ("zip:\n  - {fusion.policy: [mean, none], duration: [1]}\n", 3, "equal lengths"),
        ("grid: {duration: []}\n", 2, "needs at least one value"),
        ("seeds: [1, 1]\n", 2, "seeds must be unique"),
        ("grid: {duration: [1]}\nzip:\n  - {duration: [2]}\n", 4, "overlaps 'duration'"),
        ("grid: {duration: [1, 1]}\n", 1, "resolve to the same scenario"),
    ],
)
def test_bad_sweep_structure_is_located(
    tmp_path: Path, body: str, line: int, fragment: str
) -> None:
    sweep = write(tmp_path / "bad.yaml", f"base: {QUICKSTART}\n{body}")
    with pytest.raises(InputError) as info:
        expand_sweep(sweep)
    assert info.value.line == line
    assert fragment in str(info.value)


def test_missing_base_is_reported_at_the_base_line(tmp_path: Path) -> None:
    sweep = write(tmp_path / "bad.yaml", "seeds: 2\nbase: nowhere.yaml\n")
    with pytest.raises(InputError) as info:
        expand_sweep(sweep)
    assert (info.value.line, info.value.key) == (2, "base")


def test_inline_base_errors_point_into_the_sweep_file(tmp_path: Path) -> None:
    text = "base:\n  name: x\n  duration: 0\n  sensors: []\n"
    with pytest.raises(InputError) as info:
        expand_sweep(write(tmp_path / "inline.yaml", text))
    assert Path(info.value.file).name == "inline.yaml"
    assert info.value.line in (3, 4)


def test_command_line_set_may_not_touch_a_swept_key(tmp_path: Path) -> None:
    sweep = write(tmp_path / "g.yaml", GRID_ZIP)
    with pytest.raises(InputError, match=r"overlaps 'fusion\.policy'"):
        expand_sweep(sweep, ["fusion.policy=none"])
    plan = expand_sweep(sweep, ["world.n_walkers=3"])
    assert all("n_walkers: 3" in r.scenario_yaml for r in plan.runs)


def test_cli_dry_run_lists_every_run_and_bad_input_exits_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    sweep = write(tmp_path / "g.yaml", GRID_ZIP)
    assert main(["sweep", str(sweep), "--dry-run", "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    plan = expand_sweep(sweep)
    for run in plan.runs:
        assert run.key in out
    assert "24 runs, 24 to run" in out
    assert not (tmp_path / "out").exists()  # a dry run writes nothing
    bad = write(tmp_path / "bad.yaml", f"base: {QUICKSTART}\ngrid:\n  network.link.los.p: [1]\n")
    assert main(["sweep", str(bad), "--dry-run"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [
        "bad.yaml:3: network.link.los.p: network.link.los: unknown key (did you mean 'loss'?)"
    ]
