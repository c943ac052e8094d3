"""DukeMTMC trainval.mat (written by the test) and generic CSV files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import scipy.io

from simnet.datasets.csvfile import read_csv_tracks
from simnet.datasets.duke import START_TIMES, read_duke_mat, write_duke_mat
from simnet.errors import InputError
from simnet.world.config import CsvColumnsConfig


def duke_rows() -> np.ndarray:
    rows = []
    # person 7 walks through camera 2, later through camera 5 (local frames)
    for k in range(5):
        rows.append([2, 7, 100 + k, 500 + 3 * k, 300, 60, 150, 10 + 0.1 * k, 20, 530, 450])
    for k in range(3):
        rows.append([5, 7, 4000 + k, 900, 200 + k, 50, 140, 40, 25 + 0.1 * k, 925, 340])
    rows.append([5, 8, 4001, 100, 100, 40, 100, 41, 30, 120, 200])
    return np.array(rows, dtype=np.float64)


def test_duke_mat_round_trips_on_the_global_clock(tmp_path: Path) -> None:
    path = tmp_path / "trainval.mat"
    rows = duke_rows()
    write_duke_mat(path, rows)
    assert scipy.io.loadmat(str(path))["trainData"].shape == (9, 11)
    cams = read_duke_mat(path)
    assert list(cams) == ["camera2", "camera5"]
    g2 = 100 + START_TIMES[1] - 1  # global frame of camera 2's local frame 100
    g5 = 4000 + START_TIMES[4] - 1
    first = min(g2, g5)
    c2, c5 = cams["camera2"], cams["camera5"]
    assert c2.n_frames == c5.n_frames == max(g2 + 4, g5 + 2) - first + 1
    assert c2.fps == 60.0 and (c2.width, c2.height) == (1920, 1080)
    assert c2.gt.frame.tolist() == [g2 - first + 1 + k for k in range(5)]
    np.testing.assert_allclose(c2.gt.boxes, rows[:5, 3:7])
    np.testing.assert_allclose(c2.gt.xy, rows[:5, 7:9])
    assert c5.gt.ids.tolist() == [7, 7, 8, 7]
    assert set(c2.gt.identities) & set(c5.gt.identities) == {7}  # global identities
    one = read_duke_mat(path, cameras=[5], frames=(g5 + 1, g5 + 2))
    assert list(one) == ["camera5"] and one["camera5"].gt.frame.tolist() == [1, 1, 2]


@pytest.mark.parametrize(
    ("col", "value", "key"), [(0, 9, "camera"), (5, -2, "width"), (2, 0, "frame")]
)
def test_duke_errors_name_row_and_column(tmp_path: Path, col: int, value: float, key: str) -> None:
    rows = duke_rows()
    rows[3, col] = value
    path = tmp_path / "bad.mat"
    write_duke_mat(path, rows)
    with pytest.raises(InputError) as err:
        read_duke_mat(path)
    assert err.value.key == f"trainData[row 4].{key}"
    assert err.value.file is not None and err.value.file.endswith("bad.mat")
    scipy.io.savemat(str(tmp_path / "other.mat"), {"x": rows})
    with pytest.raises(InputError, match="trainData"):
        read_duke_mat(tmp_path / "other.mat")
    (tmp_path / "junk.mat").write_text("not a mat file")
    with pytest.raises(InputError):
        read_duke_mat(tmp_path / "junk.mat")


CSV = """cam,frame,pid,x0,y0,w,h,wx,wy
a,1,1,10,20,30,60,1.0,2.0
b,1,1,50,20,30,60,1.0,2.0
a,2,1,12,20,30,60,1.1,2.0
a,2,2,80,25,28,55,4.0,1.0
"""
COLUMNS = CsvColumnsConfig(
    camera="cam", id="pid", left="x0", top="y0", width="w", height="h", x="wx", y="wy"
)


def test_csv_multi_camera(tmp_path: Path) -> None:
    path = tmp_path / "tracks.csv"
    path.write_text(CSV)
    cams = read_csv_tracks(path, COLUMNS)
    assert sorted(cams) == ["a", "b"]
    a = cams["a"]
    assert a.frame.tolist() == [1, 2, 2] and a.ids.tolist() == [1, 1, 2]
    np.testing.assert_allclose(a.boxes[2], [80, 25, 28, 55])
    np.testing.assert_allclose(a.xy[1], [1.1, 2.0])
    assert a.source_row.tolist() == [0, 2, 3]
    single = read_csv_tracks(path, COLUMNS.model_copy(update={"camera": None}))
    assert list(single) == ["tracks"] and len(single["tracks"]) == 4


@pytest.mark.parametrize(
    ("old", "new", "line", "key"),
    [
        ("a,2,2,80,25,28,55", "a,2,2,80,25,-28,55", 5, "w"),
        ("a,2,1,12", "a,0,1,12", 4, "frame"),
        ("b,1,1,50", "b,1,1,5o", 3, "x0"),
        ("b,1,1,50", "b,1,0,50", 3, "pid"),
    ],
)
def test_csv_errors_name_line_and_column(
    tmp_path: Path, old: str, new: str, line: int, key: str
) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(CSV.replace(old, new))
    with pytest.raises(InputError) as err:
        read_csv_tracks(path, COLUMNS)
    assert (err.value.line, err.value.key) == (line, key)


def test_csv_missing_column(tmp_path: Path) -> None:
    path = tmp_path / "t.csv"
    path.write_text(CSV)
    with pytest.raises(InputError, match="missing column 'score'"):
        read_csv_tracks(path, COLUMNS.model_copy(update={"score": "score"}))
