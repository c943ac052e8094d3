"""Malformed scenarios: exit status 2, the exact one-line message, no output folder."""

from __future__ import annotations

from pathlib import Path

import pytest

from simnet.cli import main
from trackers import available_trackers

REPO = Path(__file__).resolve().parents[2]

BASE = """name: bad
duration: 10
sensors:
  - id: a
  - id: b
"""

CASES: dict[str, tuple[str, str]] = {
    "syntax": (
        "name: bad\nduration: [1, 2\nsensors: []\n",
        "syntax.yaml:3: YAML syntax error: expected ',' or ']', but got ':'",
    ),
    "unknown_key": (
        BASE + "durration: 5\n",
        "unknown_key.yaml:6: durration: unknown key (did you mean 'duration'?)",
    ),
    "wrong_type": (
        BASE.replace("duration: 10", "duration: ten"),
        "wrong_type.yaml:2: duration: must be a valid number (got 'ten')",
    ),
    "negative_duration": (
        BASE.replace("duration: 10", "duration: -5"),
        "negative_duration.yaml:2: duration: must be greater than 0 (got -5)",
    ),
    "fps_zero": (
        BASE.replace("  - id: b\n", "  - id: b\n    camera:\n      fps: 0\n"),
        "fps_zero.yaml:7: sensors[1].camera.fps: must be greater than 0 (got 0)",
    ),
    "duplicate_id": (
        BASE.replace("id: b", "id: a"),
        "duplicate_id.yaml:5: sensors[1].id: duplicate sensor id 'a' (first used by sensors[0])",
    ),
    "unknown_node": (
        BASE
        + "network:\n  topology:\n    kind: edges\n    edges:\n      - [a, b]\n      - [b, c]\n",
        "unknown_node.yaml:11: network.topology.edges[1][1]: unknown node 'c'",
    ),
    "loss_range": (
        BASE + "network:\n  link:\n    loss: {kind: bernoulli, p: 1.5}\n",
        "loss_range.yaml:8: network.link.loss.p: must be less than or equal to 1 (got 1.5)",
    ),
    "empty": ("", "empty.yaml: empty scenario"),
    "comments_only": ("# nothing here\n", "comments_only.yaml: empty scenario"),
    "list_for_map": (
        BASE + "network: [ring, full]\n",
        "list_for_map.yaml:6: network: must be a mapping (got a list)",
    ),
    "top_level_list": (
        "- name: bad\n",
        "top_level_list.yaml:1: a scenario must be a mapping of keys (got a list)",
    ),
    "no_sensors": (
        "name: bad\nduration: 3\nsensors: []\n",
        "no_sensors.yaml:3: sensors: must have at least 1 item, not 0",
    ),
    "missing_required": (
        "name: bad\nsensors:\n  - id: a\n",
        "missing_required.yaml:1: duration: required key is missing",
    ),
}


def _run(tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, text: str):
    f = tmp_path / f"{name}.yaml"
    f.write_text(text)
    out = tmp_path / "out"
    rc = main(["run", str(f), "--out", str(out), "--quiet"])
    err = capsys.readouterr().err.strip()
    return rc, err, out


@pytest.mark.parametrize("name", sorted(CASES))
def test_malformed_scenario(tmp_path, capsys, name):
    text, expected = CASES[name]
    rc, err, out = _run(tmp_path, capsys, name, text)
    assert rc == 2
    assert err == expected
    assert not out.exists()
    assert not any(p.name.startswith(".out") for p in tmp_path.iterdir())


def test_unknown_tracker(tmp_path, capsys):
    rc, err, out = _run(tmp_path, capsys, "trk", BASE + "tracker:\n  id: sortt\n")
    known = ", ".join(available_trackers())
    assert rc == 2
    assert err == (
        f"trk.yaml:7: tracker.id: unknown tracker 'sortt' (did you mean 'sort'?) "
        f"(available: {known})"
    )
    assert not out.exists()


def test_missing_file(tmp_path, capsys):
    rc = main(["run", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "out")])
    assert rc == 2
    assert capsys.readouterr().err.strip() == "nope.yaml: file not found"
    assert not (tmp_path / "out").exists()


def test_bad_override_names_the_flag(tmp_path, capsys):
    rc = main(
        [
            "run",
            str(REPO / "scenarios" / "quickstart.yaml"),
            "--out",
            str(tmp_path / "o"),
            "--set",
            "sensors[1].camera.fps=0",
        ]
    )
    assert rc == 2
    assert capsys.readouterr().err.strip() == (
        "quickstart.yaml: --set sensors[1].camera.fps: must be greater than 0 (got 0)"
    )
    assert not (tmp_path / "o").exists()


def test_bad_command_line_is_one_line(capsys):
    rc = main(["run", "x.yaml", "--bogus"])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1
    assert "--bogus" in err


def test_validate_reports_every_file(tmp_path, capsys):
    good = REPO / "scenarios" / "quickstart.yaml"
    bad = tmp_path / "neg.yaml"
    bad.write_text(BASE.replace("duration: 10", "duration: -1"))
    rc = main(["validate", str(good), str(bad)])
    cap = capsys.readouterr()
    assert rc == 2
    assert f"{good}: ok" in cap.out
    assert cap.err.strip() == "neg.yaml:2: duration: must be greater than 0 (got -1)"


def test_quickstart_validates(capsys):
    assert main(["validate", str(REPO / "scenarios" / "quickstart.yaml")]) == 0


def test_schema_is_json(capsys):
    import json

    assert main(["schema"]) == 0
    schema = json.loads(capsys.readouterr().out)
    assert schema["title"] == "Scenario"
    assert "sensors" in schema["properties"]
