"""Parsing is bounded, names cannot escape their folder, numbers are finite numbers."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from simnet.errors import InputError
from simnet.yamlsource import MAX_ALIASES, load_yaml, parse_value
from tests.safety.helpers import QUICKSTART, REPO, assert_one_line, listing, run_cli

LAUGHS = "a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n" + "".join(
    f"{c}: &{c} [{', '.join(['*' + p] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi", strict=True)
)


def _load_error(tmp_path: Path, text: str | bytes) -> str:
    file = tmp_path / "f.yaml"
    file.write_bytes(text.encode() if isinstance(text, str) else text)
    with pytest.raises(InputError) as info:
        load_yaml(file)
    return info.value.one_line()


def test_a_billion_laughs_is_refused_in_under_a_second(tmp_path: Path) -> None:
    # CPU time of this process: the bound is on the work done, not on a shared machine's load
    start = time.process_time()
    message = _load_error(tmp_path, LAUGHS)
    assert time.process_time() - start < 1.0
    # 9^7 nodes under g pass the bound first (g is on line 7)
    assert message == "f.yaml:7: g: aliases expand to more than 1000000 nodes"


def test_too_many_aliases_are_refused(tmp_path: Path) -> None:
    text = "a: &a 1\nb: [" + ", ".join(["*a"] * (MAX_ALIASES + 1)) + "]\n"
    assert _load_error(tmp_path, text) == f"f.yaml:2: b: more than {MAX_ALIASES} aliases"


def test_deep_nesting_is_refused_without_recursion_error(tmp_path: Path) -> None:
    start = time.process_time()
    message = _load_error(tmp_path, "a: " + "[" * 5000 + "]" * 5000 + "\n")
    assert time.process_time() - start < 2.0
    assert message == "f.yaml:1: nested deeper than 64 levels"


def test_duplicate_keys_are_refused_at_the_second_one(tmp_path: Path) -> None:
    text = "name: a\nworld:\n  kind: walkers\n  n_walkers: 3\n  n_walkers: 30\n"
    assert _load_error(tmp_path, text) == "f.yaml:5: world.n_walkers: duplicate key 'n_walkers'"


def test_nul_bytes_and_non_utf8_are_one_line_with_their_line(tmp_path: Path) -> None:
    assert _load_error(tmp_path, "name: a\nseed: 1\x00\n") == (
        "f.yaml:2: seed: NUL byte in the file (not a text file?)"
    )
    assert _load_error(tmp_path, b"name: a\n\nseed: \xff\n") == (
        "f.yaml:3: seed: not UTF-8 text (byte 0xff)"
    )


def test_python_tags_are_refused(tmp_path: Path) -> None:
    message = _load_error(tmp_path, "name: !!python/object/apply:os.system ['true']\n")
    assert message.startswith("f.yaml:1: name: tag 'tag:yaml.org,2002:python/object/apply")


def test_yaml_1_2_exponents_are_numbers() -> None:
    assert parse_value("1e6") == 1e6 and parse_value("1.0e6") == 1e6
    assert parse_value("'5'") == "5" and parse_value("5") == 5


def test_a_fifo_scenario_is_refused_without_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "scenario.yaml"
    os.mkfifo(fifo)
    code = "from simnet.cli import main; import sys; sys.exit(main())"
    env = {**os.environ, "PYTHONPATH": str(REPO)}
    proc = subprocess.run(
        [sys.executable, "-c", code, "validate", str(fifo)],
        capture_output=True, text=True, timeout=60, env=env, check=False,
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.splitlines() == [
        "scenario.yaml: not a regular file (a FIFO), expected a scenario or sweep file"
    ]


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("sensors[0].id", "../../../x"),
        ("sensors[0].id", "a/b"),
        ("name", "/abs/path"),
        ("name", "../../x"),
        ("name", ".."),
        ("name", ".hidden"),
    ],
)
def test_ids_and_names_that_are_not_safe_file_names_are_refused(
    key: str, value: str, tmp_path: Path, capsys
) -> None:
    rc, lines, _ = run_cli(
        ["run", QUICKSTART, "--set", f"{key}={value}", "--out", tmp_path / "o"], capsys
    )
    assert rc == 2
    assert_one_line(lines, f"quickstart.yaml: --set {key}: not a safe name {value!r}")
    assert listing(tmp_path) == set()


def test_a_sweep_name_that_escapes_is_refused(tmp_path: Path, capsys) -> None:
    sweep = tmp_path / "s.yaml"
    sweep.write_text(f"name: ../../x\nbase: {QUICKSTART}\nseeds: 2\n")
    rc, lines, _ = run_cli(["sweep", sweep, "--dry-run"], capsys)
    assert rc == 2
    assert_one_line(lines, "s.yaml:1: name: not a safe name '../../x'")


@pytest.mark.parametrize(
    ("assignment", "message"),
    [
        ("duration=.inf", "must be a finite number (got inf)"),
        ("duration=true", "must be a valid number (got true)"),
        ("duration='5'", "must be a valid number (got '5')"),
        ("network.link.latency=.nan", "must be a finite number (got nan)"),
        ("world.region=[0, 0, .inf, 30]", "must be a finite number (got inf)"),
        ("world.region=[0, 0, true, 30]", "world.region[2]: must be a valid number (got true)"),
    ],
)
def test_numbers_are_finite_numbers(assignment: str, message: str, tmp_path: Path, capsys) -> None:
    rc, lines, _ = run_cli(["validate", QUICKSTART, "--set", assignment], capsys)
    assert rc == 2
    assert message in assert_one_line(lines, "quickstart.yaml: --set ")


@pytest.mark.parametrize(
    ("assignment", "key", "needed"),
    [
        ("duration=1e308", "duration", "frames"),
        ("world.n_walkers=1000000", "world.n_walkers", "1000000 people: at most 100000"),
        ("sensors[0].camera.fps=1e9", "duration", "frames"),
    ],
)
def test_sizes_that_would_exhaust_time_or_memory_are_refused_with_the_number(
    assignment: str, key: str, needed: str, tmp_path: Path, capsys
) -> None:
    start = time.perf_counter()
    rc, lines, _ = run_cli(
        ["run", QUICKSTART, "--set", assignment, "--out", tmp_path / "o"], capsys
    )
    assert time.perf_counter() - start < 5.0
    assert rc == 2
    assert needed in assert_one_line(lines, "quickstart.yaml:")
    assert f": {key}: " in lines[0]
    assert listing(tmp_path) == set()
