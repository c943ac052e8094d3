"""``simnet eval`` / ``simnet report`` command functions and the Markdown reports."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from analysis.mot_eval import evaluate_mot_dirs
from analysis.report import collect_runs, markdown_table, write_report
from simnet.cli_eval import COMMANDS, eval_cmd, report_cmd
from simnet.errors import InputError
from tests.analysis.fake_run import make_run

TUD = ("TUD-Campus", "TUD-Stadtmitte")


@pytest.fixture
def results(tmp_path: Path, mot15: Path) -> Path:
    out = tmp_path / "results"
    out.mkdir()
    for seq in TUD:
        (out / f"{seq}.txt").write_text((mot15 / seq / "ref" / "test.txt").read_text())
    return out


def test_eval_dirs_table(mot15: Path, results: Path) -> None:
    table = evaluate_mot_dirs(mot15, results, sequences=list(TUD))
    assert list(table.index) == [*TUD, "COMBINED"]
    assert table.loc["TUD-Campus", "MOTA"] == pytest.approx(0.526462, abs=1e-6)
    assert table.loc["COMBINED", "FP"] == 13 + 45 and table.loc["COMBINED", "IDSW"] == 14


def test_eval_cmd_prints_and_writes(
    mot15: Path, results: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "m.json"
    eval_cmd(mot15, results, seq=list(TUD), output=out)
    printed = capsys.readouterr().out
    assert "TUD-Campus" in printed and "52.65" in printed and "COMBINED" in printed
    data = json.loads(out.read_text())
    assert data["TUD-Stadtmitte"]["IDSW"] == 7
    assert set(COMMANDS) == {"eval", "report"}


def test_eval_malformed_line_names_file_and_line(mot15: Path, results: Path) -> None:
    path = results / "TUD-Campus.txt"
    lines = path.read_text().splitlines()
    lines[4] = "5,3,10,10,-4,20,1,-1,-1,-1"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError) as info:
        eval_cmd(mot15, results, seq=["TUD-Campus"])
    assert str(info.value) == "TUD-Campus.txt:5: column 5 (width): must be >= 0 (got -4)"
    assert info.value.line == 5


def test_eval_unknown_sequence_and_missing_file(mot15: Path, results: Path) -> None:
    (results / "NoSuchSeq.txt").write_text("1,1,0,0,10,10\n")
    with pytest.raises(InputError, match=r"NoSuchSeq.txt: unknown sequence 'NoSuchSeq'"):
        eval_cmd(mot15, results, seq=list(TUD))
    (results / "NoSuchSeq.txt").unlink()
    with pytest.raises(InputError, match=r"ADL-Rundle-6.txt: result file .* not found"):
        eval_cmd(mot15, results)


def test_eval_frame_beyond_sequence_and_duplicate_id(mot15: Path, results: Path) -> None:
    path = results / "TUD-Campus.txt"
    path.write_text("1,1,0,0,10,10\n\n72,1,0,0,10,10\n")  # TUD-Campus has 71 frames
    with pytest.raises(InputError, match=r"TUD-Campus.txt:3: column 1 \(frame\): 72 is beyond"):
        eval_cmd(mot15, results, seq=["TUD-Campus"])
    path.write_text("1,1,0,0,10,10\n1,2,0,0,10,10\n1,2,5,0,10,10\n")
    with pytest.raises(InputError, match=r"TUD-Campus.txt:3: tracker output: id 2 appears"):
        eval_cmd(mot15, results, seq=["TUD-Campus"])


def test_run_report(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    run = make_run(tmp_path / "run", seed=3)
    report_cmd(run, tmp_path / "rep")
    text = (tmp_path / "rep" / "report.md").read_text()
    assert "## Multi-camera tracking" in text and "| cam0 |" in text
    assert (tmp_path / "rep" / "topdown.png").stat().st_size > 0
    assert str(tmp_path / "rep" / "report.md") in capsys.readouterr().out


def test_sweep_report(tmp_path: Path) -> None:
    for policy in ("mean", "orientation"):
        for seed in (1, 2):
            make_run(
                tmp_path / "sweep" / "runs" / f"{policy}-{seed}",
                seed=seed,
                policy=policy,
                loss=0.2 if seed == 2 else 0.0,
            )
    table, swept = collect_runs(tmp_path / "sweep")
    assert swept == ["fusion.policy", "network.link.loss.p"]
    assert len(table) == 4
    orient = table[table["fusion.policy"] == "orientation"]
    assert (orient["IDF1"] > table[table["fusion.policy"] == "mean"]["IDF1"].max()).all()
    # 3 delivered-or-dropped gallery messages each way of 2000 B over 2 nodes and 2 s
    assert orient["bytes_per_node_s"].tolist() == [3000.0, 3000.0]
    report = write_report(tmp_path / "sweep")
    text = report.read_text()
    assert "swept keys: `fusion.policy`, `network.link.loss.p`" in text
    for name in ("accuracy_vs_bandwidth.png", "idf1_vs_loss.png"):
        assert (report.parent / name).stat().st_size > 0 and name in text


def test_report_bad_folder(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="not a folder"):
        report_cmd(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(InputError, match="no run folders"):
        report_cmd(tmp_path / "empty")


def test_cli_exit_status(mot15: Path, results: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from simnet.cli import main

    (results / "TUD-Campus.txt").write_text("1,1,0,0,10\n")
    assert main(["eval", str(mot15), str(results), "--seq", "TUD-Campus"]) == 2
    assert capsys.readouterr().err.strip() == "TUD-Campus.txt:1: expected 6 to 10 columns, got 5"
    assert main(["eval", str(mot15), str(results), "--seq", "TUD-Stadtmitte"]) == 0


def test_markdown_table_prints_counts_as_integers() -> None:
    """A count column made float by a missing value still prints 13, not 13.0000."""
    df = pd.DataFrame({"camera": ["a", "b"], "FP": [13.0, np.nan], "IDF1": [1.0, 0.5]})
    assert markdown_table(df, index=False).splitlines()[2:] == [
        "| a | 13 | 1.0000 |",
        "| b |  | 0.5000 |",
    ]
