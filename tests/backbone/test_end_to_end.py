"""End to end: the quickstart writes every output; runs are reproducible."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from analysis.motio import read_mot_file
from simnet.cli import main

REPO = Path(__file__).resolve().parents[2]
QUICKSTART = REPO / "scenarios" / "quickstart.yaml"
TABLES = ("truth", "detections", "tracks", "messages", "world", "platforms")


@pytest.fixture(scope="module")
def quickstart_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("qs") / "run"
    assert main(["run", str(QUICKSTART), "--out", str(out), "--quiet"]) == 0
    return out


def test_every_output_is_written(quickstart_run: Path) -> None:
    out = quickstart_run
    for name in TABLES:
        assert (out / f"{name}.parquet").is_file(), name
    for name in ("scenario.yaml", "manifest.json", "metrics.json"):
        assert (out / name).is_file(), name
    resolved = yaml.safe_load((out / "scenario.yaml").read_text())
    assert resolved["fusion"]["period_frames"] == 10  # defaults are resolved
    assert resolved["network"]["topology"]["kind"] == "ring"
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["seed"] == 7
    assert manifest["wall_time_s"] > 0
    assert "numpy" in manifest["versions"]
    cams = [s["id"] for s in resolved["sensors"]]
    assert sorted(p.stem for p in (out / "mot").glob("*.txt")) == sorted(cams)


def test_tables_have_the_documented_columns(quickstart_run: Path) -> None:
    tracks = pd.read_parquet(quickstart_run / "tracks.parquet")
    assert list(tracks.columns) == [
        "camera",
        "frame",
        "time",
        "track_id",
        "global_id",
        "final_global_id",
        "left",
        "top",
        "width",
        "height",
    ]
    msgs = pd.read_parquet(quickstart_run / "messages.parquet")
    assert list(msgs.columns) == [
        "id",
        "src",
        "dst",
        "kind",
        "bytes",
        "hops",
        "sent_at",
        "delivered_at",
        "dropped_reason",
        "via",
        "tx",
    ]
    assert len(msgs) > 0
    delivered = msgs["delivered_at"].notna()
    assert (msgs.loc[delivered, "delivered_at"] >= msgs.loc[delivered, "sent_at"]).all()
    assert set(msgs.loc[~delivered, "dropped_reason"]) <= {
        "loss",
        "buffer",
        "link_down",
        "ttl",
        "node_down",
    }
    dets = pd.read_parquet(quickstart_run / "detections.parquet")
    assert (dets["person_id"] == -1).any() and (dets["person_id"] > 0).any()


def test_mot_files_parse_back(quickstart_run: Path) -> None:
    tracks = pd.read_parquet(quickstart_run / "tracks.parquet")
    for cam, rows in tracks.groupby("camera"):
        mot = read_mot_file(quickstart_run / "mot" / f"{cam}.txt")
        assert len(mot) == len(rows)
        rows = rows.sort_values(["frame", "track_id"])
        np.testing.assert_array_equal(mot[:, 0], rows["frame"].to_numpy())
        np.testing.assert_array_equal(mot[:, 1], rows["track_id"].to_numpy())
        np.testing.assert_allclose(mot[:, 2:6], rows[["left", "top", "width", "height"]], atol=5e-4)


def test_quickstart_accuracy(quickstart_run: Path) -> None:
    metrics = json.loads((quickstart_run / "metrics.json").read_text())
    assert set(metrics["cameras"]) == {"cam_west", "cam_southeast", "cam_northeast"}
    for cam, m in metrics["cameras"].items():
        assert m["MOTA"] > 0.5, (cam, m["MOTA"])
        assert 0 < m["IDF1"] <= 1
    assert metrics["network"]["bytes_on_air_total"] > 0


def _run_tables(tmp: Path, name: str, seed: int) -> dict[str, bytes]:
    out = tmp / name
    args = [
        "run",
        str(QUICKSTART),
        "--out",
        str(out),
        "--quiet",
        "--seed",
        str(seed),
        "--set",
        "duration=15",
    ]
    assert main(args) == 0
    return {t: (out / f"{t}.parquet").read_bytes() for t in TABLES}


def test_same_seed_gives_identical_tables(tmp_path: Path) -> None:
    a = _run_tables(tmp_path, "a", 3)
    b = _run_tables(tmp_path, "b", 3)
    c = _run_tables(tmp_path, "c", 4)
    for t in TABLES:
        assert a[t] == b[t], t
    assert a["tracks"] != c["tracks"]
    assert a["messages"] != c["messages"]


def test_failed_run_leaves_no_folder(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import simnet.outputs

    def boom(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise RuntimeError("disk full")

    monkeypatch.setattr(simnet.outputs, "_append_mot_rows", boom)  # MOT lines of any path
    out = tmp_path / "run"
    rc = main(["run", str(QUICKSTART), "--out", str(out), "--quiet", "--set", "duration=2"])
    assert rc == 1
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []
