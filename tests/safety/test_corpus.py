"""The hostile-input corpus: malformed variants of every shipped scenario and sweep file.

Each case is generated from a shipped file by changing one value (or adding one bad
construct) and is run through the CLI in this process (``simnet run`` for scenarios,
``simnet sweep --dry-run`` for sweep files). Every case must exit 2 with exactly one line
on stderr that starts with ``file:line: key:`` (the line is where the generator put the bad
value, found by searching the generated text, not by asking simnet), no traceback, nothing
written anywhere under the test's folder, within 5 s.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml

import simnet.runner  # imported here, outside the timed calls
import simnet.sweep.expand  # noqa: F401
from tests.safety.helpers import (
    SCENARIO_FILES,
    SWEEP_FILES,
    assert_one_line,
    listing,
    run_cli,
)

MARK = "__SIMNET_CORPUS_VALUE__"
BOMB = "laughs:\n  a: &a [x, x, x, x, x, x, x, x, x]\n" + "".join(
    f"  {c}: &{c} [{', '.join(['*' + p] * 9)}]\n"
    for p, c in zip("abcdefgh", "bcdefghi", strict=True)
)


@dataclass(frozen=True)
class Case:
    """One malformed file: its text, the line and key the error must name."""

    id: str
    name: str  # file name
    text: bytes
    line: int
    key: str | None
    sweep: bool


def _get(data: Any, path: tuple[Any, ...]) -> Any:
    for part in path:
        if isinstance(data, dict) and part in data:
            data = data[part]
        elif isinstance(data, list) and isinstance(part, int) and part < len(data):
            data = data[part]
        else:
            return None
    return data


def _with_value(data: dict[str, Any], path: tuple[Any, ...], value_text: str) -> tuple[str, int]:
    """YAML text of ``data`` with ``path`` set to the literal ``value_text``; and its line."""
    import copy

    data = copy.deepcopy(data)
    node = _get(data, path[:-1])
    node[path[-1]] = MARK
    text = yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=1000)
    before = text[: text.index(MARK)]
    return text.replace(MARK, value_text), before.count("\n") + 1


def _key(path: tuple[Any, ...]) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else ("." if out else "") + p
    return out


# (case name, key path, bad YAML value, applies when the parent mapping exists)
VALUE_MUTATIONS: list[tuple[str, tuple[Any, ...], str]] = [
    ("duration-inf", ("duration",), ".inf"),
    ("duration-nan", ("duration",), ".nan"),
    ("duration-bool", ("duration",), "true"),
    ("duration-string", ("duration",), "'5'"),
    ("duration-huge", ("duration",), "1.0e+308"),
    ("duration-tag", ("duration",), "!!python/object/apply:os.system ['true']"),
    ("name-parent", ("name",), "../../x"),
    ("name-absolute", ("name",), "/tmp/simnet-corpus-abs"),
    ("sensor-id-escape", ("sensors", 0, "id"), "../../../x"),
    ("seed-bool", ("seed",), "true"),
    ("fps-inf", ("sensors", 0, "camera", "fps"), ".inf"),
    ("walkers-huge", ("world", "n_walkers"), "1000000"),
    ("latency-inf", ("network", "link", "latency"), ".inf"),
    ("box-noise-inf", ("sensors", 0, "detector", "box_noise"), ".inf"),
]


def _scenario_cases(file: Path) -> list[Case]:
    data = yaml.safe_load(file.read_text(encoding="utf-8"))
    cases = []
    for label, path, value in VALUE_MUTATIONS:
        if _get(data, path[:-1]) is None or (len(path) > 1 and _get(data, path) is None):
            continue
        text, line = _with_value(data, path, value)
        cases.append(
            Case(f"{file.stem}-{label}", file.name, text.encode(), line, _key(path), False)
        )
    plain = yaml.safe_dump(data, sort_keys=False, allow_unicode=True, width=1000)
    n = plain.count("\n")
    dup = plain + f"name: {data['name']}-again\n"
    cases.append(Case(f"{file.stem}-duplicate-key", file.name, dup.encode(), n + 1, None, False))
    text, line = _with_value(data, ("duration",), "1\x00")
    cases.append(Case(f"{file.stem}-nul-byte", file.name, text.encode(), line, None, False))
    text, line = _with_value(data, ("description",), "caf\udce9")
    raw = text.encode("utf-8", errors="surrogateescape")
    cases.append(Case(f"{file.stem}-not-utf8", file.name, raw, line, None, False))
    bomb = plain + BOMB
    cases.append(Case(f"{file.stem}-alias-bomb", file.name, bomb.encode(), n + 1, None, False))
    deep = plain + "deep: " + "[" * 200 + "]" * 200 + "\n"
    cases.append(Case(f"{file.stem}-deep", file.name, deep.encode(), n + 1, None, False))
    return cases


def _sweep_cases(file: Path) -> list[Case]:
    data = yaml.safe_load(file.read_text(encoding="utf-8"))
    if isinstance(data.get("base"), str):
        data["base"] = str((file.parent / data["base"]).resolve())
    cases = []
    for label, path, value in [
        ("seeds-zero", ("seeds",), "0"),
        ("seeds-negative", ("seeds",), "-1"),
        ("name-escape", ("name",), "../../x"),
        ("set-world-rate-inf", ("set", "output.world_rate"), ".inf"),
        ("grid-huge", ("grid", "zz9"), "[0, 1, 2, 3, 4, 5, 6, 7, 8, 9]"),
    ]:
        base = data
        if path[0] == "set":
            base = {**data, "set": dict(data.get("set", {}))}
        if path[0] == "grid":  # ten axes of ten values: 10^10 runs times the sweep's own
            base = {
                **data,
                "grid": {**data.get("grid", {}), **{f"zz{i}": list(range(10)) for i in range(9)}},
            }
        text, line = _with_value(base, path, value)
        if path[0] == "grid":
            line = text.splitlines().index("grid:") + 1
        key = None if path[0] in ("grid",) else _key(path[1:] if path[0] == "set" else path)
        if path[0] == "grid":
            key = "grid"
        cases.append(Case(f"sweep-{file.stem}-{label}", file.name, text.encode(), line, key, True))
    return cases


CASES = [c for f in SCENARIO_FILES for c in _scenario_cases(f)]
CASES += [c for f in SWEEP_FILES for c in _sweep_cases(f)]


def test_the_corpus_is_large_enough() -> None:
    assert len(CASES) >= 60
    assert {c.name for c in CASES} >= {f.name for f in SCENARIO_FILES + SWEEP_FILES}


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_bad_input_is_one_located_line_and_writes_nothing(
    case: Case, tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)  # default output folders (runs/, sweeps/) would land here
    file = work / case.name
    file.write_bytes(case.text)
    before = listing(tmp_path)
    out = work / "out"
    if case.sweep:
        args = ["sweep", file, "--dry-run", "--out", out]
    else:
        args = ["run", file, "--out", out, "-q"]
    rc, lines, elapsed = run_cli(args, capsys)
    assert rc == 2, lines
    prefix = f"{case.name}:{case.line}: " + (f"{case.key}: " if case.key else "")
    assert_one_line(lines, prefix)
    assert listing(tmp_path) == before
    assert elapsed < 5.0
