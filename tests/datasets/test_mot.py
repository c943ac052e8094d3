"""MOTChallenge loaders: the real MOT15 sequences and malformed files."""

from __future__ import annotations

import configparser
from pathlib import Path

import numpy as np
import pytest

from simnet.datasets.mot import guess_flavour, load_mot_sequence
from simnet.errors import InputError

SEQUENCES = (
    "ADL-Rundle-6",
    "ADL-Rundle-8",
    "ETH-Bahnhof",
    "ETH-Pedcross2",
    "ETH-Sunnyday",
    "KITTI-13",
    "KITTI-17",
    "PETS09-S2L1",
    "TUD-Campus",
    "TUD-Stadtmitte",
    "Venice-2",
)
SEQINFO = "[Sequence]\nname=toy\nframeRate=10\nseqLength=5\nimWidth=100\nimHeight=80\n"


@pytest.mark.parametrize("name", SEQUENCES)
def test_every_mot15_sequence_loads_with_the_right_counts(mot15: Path, name: str) -> None:
    folder = mot15 / name
    ini = configparser.ConfigParser()
    ini.read(folder / "seqinfo.ini")
    raw = np.loadtxt(folder / "gt" / "gt.txt", delimiter=",", ndmin=2)
    kept = raw[raw[:, 6] != 0]  # TrackEval drops zero-marked ground truth
    det = np.loadtxt(folder / "det" / "det.txt", delimiter=",", ndmin=2)

    seq = load_mot_sequence(folder)
    assert seq.n_frames == ini.getint("Sequence", "seqLength")
    assert seq.fps == ini.getfloat("Sequence", "frameRate")
    assert (seq.width, seq.height) == (
        ini.getint("Sequence", "imWidth"),
        ini.getint("Sequence", "imHeight"),
    )
    assert len(seq.gt) == len(kept) and len(seq.ignored) == len(raw) - len(kept)
    assert len(seq.gt.frames) == len(np.unique(kept[:, 0]))
    assert len(seq.gt.identities) == len(np.unique(kept[:, 1]))
    assert seq.det is not None and len(seq.det) == len(det)
    np.testing.assert_allclose(np.sort(seq.det.score), np.sort(det[:, 6]))
    f = int(kept[0, 0])
    rows = kept[kept[:, 0] == f]
    s = seq.gt.at(f)
    np.testing.assert_allclose(seq.gt.boxes[s], rows[:, 2:6])
    np.testing.assert_array_equal(seq.gt.ids[s], rows[:, 1])


def test_world_coordinates_where_known(mot15: Path) -> None:
    tud = load_mot_sequence(mot15 / "TUD-Stadtmitte")
    assert np.isfinite(tud.gt.xy).all()
    np.testing.assert_allclose(tud.gt.xy[0], [4.4852, 5.5016])
    assert not load_mot_sequence(mot15 / "Venice-2").gt.has_world


def write_sequence(
    folder: Path, gt: str | None, det: str | None = None, ini: str = SEQINFO
) -> Path:
    (folder / "gt").mkdir(parents=True)
    (folder / "seqinfo.ini").write_text(ini)
    if gt is not None:
        (folder / "gt" / "gt.txt").write_text(gt)
    if det is not None:
        (folder / "det").mkdir()
        (folder / "det" / "det.txt").write_text(det)
    return folder


GOOD = "1,1,10,10,5,20,1,-1,-1,-1\n"


@pytest.mark.parametrize(
    ("line", "field", "message"),
    [
        ("2,1,10,10,5,20,1,-1,-1,-1,7,7", None, "columns"),
        ("2,1,10,1x,5,20,1,-1,-1,-1", "top", "not a number"),
        ("2,1,10,10,-5,20,1,-1,-1,-1", "width", ">= 0"),
        ("0,1,10,10,5,20,1,-1,-1,-1", "frame", ">= 1"),
        ("9,1,10,10,5,20,1,-1,-1,-1", "frame", "beyond seqLength"),
        ("2,0,10,10,5,20,1,-1,-1,-1", "id", ">= 1"),
    ],
)
def test_malformed_gt_names_file_and_line(
    tmp_path: Path, line: str, field: str | None, message: str
) -> None:
    folder = write_sequence(tmp_path / "toy", "# a comment\n" + GOOD + "\n" + line + "\n")
    with pytest.raises(InputError, match=message) as err:
        load_mot_sequence(folder)
    assert err.value.file is not None and err.value.file.endswith("gt.txt")
    assert err.value.line == 4  # comment, good row, blank line, bad row
    assert err.value.key == field
    assert str(err.value).startswith("gt.txt:4")


def test_malformed_det_and_seqinfo(tmp_path: Path) -> None:
    folder = write_sequence(tmp_path / "a", GOOD, det="1,-1,1,2,3,4,0.9\n1,-1,1,2,3\n")
    with pytest.raises(InputError) as err:
        load_mot_sequence(folder)
    assert err.value.file.endswith("det.txt") and err.value.line == 2  # type: ignore[union-attr]
    folder = write_sequence(tmp_path / "b", GOOD, ini=SEQINFO.replace("frameRate=10\n", ""))
    with pytest.raises(InputError, match="frameRate"):
        load_mot_sequence(folder)
    folder = write_sequence(tmp_path / "c", GOOD, ini=SEQINFO.replace("=10", "=fast"))
    with pytest.raises(InputError, match="frameRate") as err:
        load_mot_sequence(folder)
    assert err.value.line == 3
    (tmp_path / "d").mkdir()
    with pytest.raises(InputError, match=r"seqinfo\.ini"):
        load_mot_sequence(tmp_path / "d")
    folder = write_sequence(tmp_path / "e", None)
    with pytest.raises(InputError, match="neither"):
        load_mot_sequence(folder)


def test_mot17_filtering_follows_the_official_evaluation(tmp_path: Path) -> None:
    gt = "\n".join(
        [
            "1,1,10,10,5,20,1,1,0.9",  # pedestrian: kept
            "1,2,30,10,5,20,0,1,0.5",  # pedestrian marked 0: ignored
            "1,3,50,10,5,20,1,7,1.0",  # static person (distractor): ignored
            "1,4,70,10,5,20,0,3,1.0",  # car: dropped
            "2,1,11,10,5,20,1,1,0.25",
            "2,5,60,10,5,20,1,12,1.0",  # reflection (distractor): ignored
        ]
    )
    folder = write_sequence(tmp_path / "MOT17-02-FRCNN", gt + "\n")
    assert guess_flavour(folder) == "mot17"
    seq = load_mot_sequence(folder)
    assert seq.gt.ids.tolist() == [1, 1]
    np.testing.assert_allclose(seq.gt.visibility, [0.9, 0.25])
    assert sorted(seq.ignored.ids.tolist()) == [2, 3, 5]
    assert np.isnan(seq.gt.xy).all()
    bad = write_sequence(tmp_path / "MOT16-09", "1,1,10,10,5,20,1,1,1.5\n")
    with pytest.raises(InputError, match=r"\[0, 1\]") as err:
        load_mot_sequence(bad)
    assert err.value.key == "visibility" and err.value.line == 1
    # the same rows read as MOT15 keep everything not zero-marked
    assert len(load_mot_sequence(folder, flavour="mot15").gt) == 4
