"""``validate`` checks the files a scenario references, and names the scenario's line."""

from __future__ import annotations

from pathlib import Path

import pytest

from simnet.cli import main
from tests.safety.helpers import QUICKSTART, SWEEP_FILES, assert_one_line, listing, run_cli

SEQINFO = """[Sequence]
name=tiny
imDir=img1
frameRate=10
seqLength=3
imWidth=640
imHeight=480
imExt=.jpg
"""
GT = "1,1,10,20,30,60,1,-1,-1,-1\n2,1,12,20,30,60,1,-1,-1,-1\n3,1,14,20,30,60,1,-1,-1,-1\n"
DET = "1,-1,10,20,30,60,0.9,-1,-1,-1\n2,-1,12,20,30,60,0.8,-1,-1,-1\n"
SCENARIO = """name: tiny
duration: 1
world:
  kind: dataset
  format: mot
  root: .
  sequence: seq
sensors:
  - id: cam
    source: {detections: det}
"""


def _dataset(tmp_path: Path, det: str = DET, gt: str | bytes = GT) -> Path:
    seq = tmp_path / "seq"
    (seq / "gt").mkdir(parents=True)
    (seq / "det").mkdir()
    (seq / "seqinfo.ini").write_text(SEQINFO)
    (seq / "gt" / "gt.txt").write_bytes(gt if isinstance(gt, bytes) else gt.encode())
    (seq / "det" / "det.txt").write_text(det)
    scenario = tmp_path / "tiny.yaml"
    scenario.write_text(SCENARIO)
    return scenario


def test_a_valid_dataset_scenario_validates(tmp_path: Path, capsys) -> None:
    scenario = _dataset(tmp_path)
    rc, lines, _ = run_cli(["validate", scenario], capsys)
    assert (rc, lines) == (0, [])


@pytest.mark.parametrize(
    ("det", "gt", "expected"),
    [
        (DET.replace("12,20", "12,nan"), GT, "det.txt:2: column 4 (top): must be a finite number"),
        (DET.replace("12,20", "12,abc"), GT, "det.txt:2: column 4 (top): not a number (got 'abc')"),
        (DET, "", "gt.txt: no ground-truth rows (empty file)"),
        (DET, b"1,1,\xff\n", "gt.txt:1: expected 6 to 10 columns"),
    ],
    ids=["det-nan", "det-text", "gt-empty", "gt-not-utf8"],
)
def test_a_malformed_sequence_file_is_reported_at_the_scenario_key(
    det: str, gt: str | bytes, expected: str, tmp_path: Path, capsys
) -> None:
    scenario = _dataset(tmp_path, det, gt)
    before = listing(tmp_path)
    rc, lines, _ = run_cli(["validate", scenario], capsys)
    assert rc == 2
    assert_one_line(lines, f"tiny.yaml:7: world.sequence: {expected}")
    rc, lines, _ = run_cli(["run", scenario, "--out", tmp_path / "out", "-q"], capsys)
    assert rc == 2  # run refuses with the same line, before simulating, writing nothing
    assert_one_line(lines, f"tiny.yaml:7: world.sequence: {expected}")
    assert listing(tmp_path) == before


def test_a_missing_sequence_folder_names_the_scenario_line(tmp_path: Path, capsys) -> None:
    scenario = _dataset(tmp_path)
    scenario.write_text(SCENARIO.replace("sequence: seq", "sequence: NOPE"))
    rc, lines, _ = run_cli(["validate", scenario], capsys)
    assert rc == 2
    assert_one_line(lines, "tiny.yaml:7: world.sequence: ")
    assert "NOPE does not exist" in lines[0]


def test_a_missing_or_malformed_graphml_is_reported_with_the_scenario_line(
    tmp_path: Path, capsys
) -> None:
    text = QUICKSTART.read_text().replace(
        "topology: {kind: ring}", "topology: {kind: file, format: graphml, path: net.graphml}"
    )
    line = text.splitlines().index("  topology: {kind: file, format: graphml, path: net.graphml}")
    scenario = tmp_path / "q.yaml"
    scenario.write_text(text)
    rc, lines, _ = run_cli(["validate", scenario], capsys)
    assert rc == 2
    assert_one_line(lines, f"q.yaml:{line + 1}: network.topology.path: net.graphml: file not found")
    (tmp_path / "net.graphml").write_text("<graphml><graph><node id='cam_west'/>")
    rc, lines, _ = run_cli(["validate", scenario], capsys)
    assert rc == 2
    assert_one_line(lines, f"q.yaml:{line + 1}: network.topology.path: net.graphml")
    assert "GraphML" in lines[0]


def test_an_edge_list_that_is_not_text_is_one_line(tmp_path: Path, capsys) -> None:
    (tmp_path / "edges.txt").write_bytes(b"cam_west \xff\xfe\n")
    edges = "network.topology={kind: file, path: edges.txt}"
    scenario = tmp_path / "q.yaml"
    scenario.write_text(QUICKSTART.read_text())
    rc, lines, _ = run_cli(["validate", scenario, "--set", edges], capsys)
    assert rc == 2
    assert_one_line(lines, "q.yaml:39: network.topology.path: edges.txt: not UTF-8 text")


def test_validate_accepts_sweep_files(capsys) -> None:
    small = [f for f in SWEEP_FILES if f.stem in ("quickstart_loss", "latency")]
    capsys.readouterr()
    assert main(["validate", *map(str, small)]) == 0
    printed = capsys.readouterr()
    assert printed.err == ""
    assert printed.out.splitlines() == [
        f"{small[0]}: ok (sweep latency of 60 runs)",
        f"{small[1]}: ok (sweep quickstart_loss of 24 runs)",
    ]


@pytest.mark.slow
def test_validate_accepts_every_shipped_sweep_file(capsys) -> None:
    rc, lines, _ = run_cli(["validate", *SWEEP_FILES], capsys)
    assert (rc, lines) == (0, [])


def test_a_fifo_inside_a_referenced_sequence_is_refused_without_blocking(
    tmp_path: Path, capsys
) -> None:
    import os

    scenario = _dataset(tmp_path)
    det = tmp_path / "seq" / "det" / "det.txt"
    det.unlink()
    os.mkfifo(det)  # reading it would block forever
    rc, lines, elapsed = run_cli(["validate", scenario], capsys)
    assert rc == 2
    assert_one_line(
        lines, "tiny.yaml:7: world.sequence: seq/det/det.txt: not a regular file (a FIFO)"
    )
    assert elapsed < 5.0


def test_validate_opens_the_files_a_sweep_references(tmp_path: Path, capsys) -> None:
    sweep = tmp_path / "s.yaml"
    sweep.write_text(
        f"base: {QUICKSTART}\n"
        "set: {duration: 1, network.topology: {kind: file, path: nope.graphml}}\nseeds: 2\n"
    )
    rc, lines, _ = run_cli(["validate", sweep], capsys)
    assert rc == 2
    assert_one_line(lines, "s.yaml: network.topology.path: nope.graphml: file not found")
