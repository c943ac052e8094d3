"""MOTChallenge file reading and writing: parsing, padding, strict errors with file and line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analysis.motio import MotFormatError, read_mot_file, read_seqinfo, write_mot_file


def _write(tmp_path: Path, text: str, name: str = "det.txt") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def test_comma_file_with_ten_columns(tmp_path: Path) -> None:
    path = _write(tmp_path, "1,2,10.5,20,30,40,0.9,-1,-1,-1\n2,2,11,21,30,40,0.8,-1,-1,-1\n")
    rows = read_mot_file(path)
    assert rows.shape == (2, 10) and rows.dtype == np.float64
    np.testing.assert_array_equal(rows[0], [1, 2, 10.5, 20, 30, 40, 0.9, -1, -1, -1])


def test_whitespace_file_with_six_columns_is_padded(tmp_path: Path) -> None:
    path = _write(tmp_path, "1 7 1 2 3 4\n\n# comment\n3\t8\t5 6 7 8\n")
    rows = read_mot_file(path)
    np.testing.assert_array_equal(rows[:, :6], [[1, 7, 1, 2, 3, 4], [3, 8, 5, 6, 7, 8]])
    assert (rows[:, 6:] == -1).all()


def test_mixed_column_counts_and_trailing_comma(tmp_path: Path) -> None:
    path = _write(tmp_path, "1,1,0,0,5,5,\n1,2,0,0,5,5,1,3,4,5\n")
    rows = read_mot_file(path)
    np.testing.assert_array_equal(rows[0], [1, 1, 0, 0, 5, 5, -1, -1, -1, -1])
    np.testing.assert_array_equal(rows[1], [1, 2, 0, 0, 5, 5, 1, 3, 4, 5])


def test_empty_file(tmp_path: Path) -> None:
    assert read_mot_file(_write(tmp_path, "")).shape == (0, 10)
    assert read_mot_file(_write(tmp_path, "\n  \n", "b.txt")).shape == (0, 10)


def test_negative_width_names_file_line_and_column(tmp_path: Path) -> None:
    lines = [f"{k},1,0,0,10,10,1,-1,-1,-1" for k in range(1, 17)] + ["17,1,0,0,-3.2,10,1,-1,-1,-1"]
    path = _write(tmp_path, "\n".join(lines) + "\n")
    with pytest.raises(MotFormatError) as info:
        read_mot_file(path)
    err = info.value
    assert str(err) == "det.txt:17: column 5 (width): must be >= 0 (got -3.2)"
    assert (Path(err.file), err.line, err.field) == (path, 17, "width")


@pytest.mark.parametrize(
    ("line", "message", "field"),
    [
        ("1,1,0,0,10", "expected 6 to 10 columns, got 5", None),
        ("1,1,0,0,10,10,1,-1,-1,-1,7", "expected 6 to 10 columns, got 11", None),
        ("1,1,abc,0,10,10", "column 3 (left): not a number (got 'abc')", "left"),
        ("0,1,0,0,10,10", "column 1 (frame): must be >= 1 (got 0)", "frame"),
        ("1.5,1,0,0,10,10", "column 1 (frame): must be an integer (got 1.5)", "frame"),
        ("2,1.25,0,0,10,10", "column 2 (id): must be an integer (got 1.25)", "id"),
        ("2,1,0,0,10,-1", "column 6 (height): must be >= 0 (got -1)", "height"),
        ("2,1,nan,0,10,10", "column 3 (left): must be a finite number (got nan)", "left"),
    ],
)
def test_malformed_line(tmp_path: Path, line: str, message: str, field: str | None) -> None:
    path = _write(tmp_path, "1,1,0,0,10,10\n\n" + line + "\n", "res.txt")
    with pytest.raises(MotFormatError) as info:
        read_mot_file(path)
    assert str(info.value) == f"res.txt:3: {message}"
    assert info.value.line == 3 and info.value.field == field


def test_min_cols(tmp_path: Path) -> None:
    path = _write(tmp_path, "1,1,0,0,10,10\n")
    with pytest.raises(MotFormatError, match="expected 7 to 10 columns, got 6"):
        read_mot_file(path, min_cols=7)


def test_round_trip(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    rows = np.column_stack(
        [
            rng.integers(1, 50, 40),
            rng.integers(1, 9, 40),
            rng.uniform(-5, 600, (40, 2)).round(3),
            rng.uniform(1, 200, (40, 2)).round(3),
        ]
    )
    path = tmp_path / "sub" / "out.txt"
    write_mot_file(path, rows)
    back = read_mot_file(path)
    np.testing.assert_allclose(back[:, :6], rows, rtol=1e-9)
    assert (back[:, 6] == 1).all() and (back[:, 7:] == -1).all()
    assert path.read_text().splitlines()[0].count(",") == 9


def test_write_empty(tmp_path: Path) -> None:
    path = tmp_path / "e.txt"
    write_mot_file(path, np.zeros((0, 6)))
    assert read_mot_file(path).shape == (0, 10)


def test_read_real_gt(mot15: Path) -> None:
    rows = read_mot_file(mot15 / "TUD-Campus" / "gt" / "gt.txt")
    assert rows.shape == (359, 10)
    np.testing.assert_array_equal(rows[0], [1, 1, 399, 182, 121, 229, 1, -1, -1, -1])


def test_seqinfo_real(mot15: Path) -> None:
    info = read_seqinfo(mot15 / "TUD-Campus" / "seqinfo.ini")
    assert info["seqLength"] == 71 and info["frameRate"] == 25.0
    assert (info["imWidth"], info["imHeight"], info["name"]) == (640, 480, "TUD-Campus")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "[Sequence]\nname=x\nseqLength=abc\n",
            "seqinfo.ini:3: seqLength: must be an integer (got 'abc')",
        ),
        ("[Sequence]\nseqLength=5\nframeRate=0\n", "seqinfo.ini:3: frameRate: must be > 0 (got 0)"),
        ("[Sequence]\nseqLength 5\n", "seqinfo.ini:2: expected 'key=value', got 'seqLength 5'"),
        ("[Sequence]\nseqLength=5\nseqLength=6\n", "seqinfo.ini:3: seqLength: duplicate key"),
        ("[Other]\nseqLength=5\n", "seqinfo.ini: missing [Sequence] section"),
        ("[Sequence]\nname=x\n", "seqinfo.ini: seqLength: missing key in [Sequence]"),
    ],
)
def test_seqinfo_errors(tmp_path: Path, text: str, message: str) -> None:
    path = _write(tmp_path, text, "seqinfo.ini")
    with pytest.raises(MotFormatError) as info:
        read_seqinfo(path)
    assert str(info.value) == message
