"""Same scenario + seed → the same run outputs, checked against digests stored in this file.

The scenario is written here with every setting that matters explicit (not a shipped scenario,
whose defaults other work may change). The digests were recorded on the engine before the
scale work (issue 19): logging, streaming, metrics and sensing optimisations must reproduce
them. A table is hashed by content (column names, then each column's values in row order as
int64 / float64 bytes or UTF-8 strings), not by its Parquet bytes, so the file layout (row
groups, dictionary encoding) may change while the data may not.

Intended changes of the stored figures are documented next to them.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml

from simnet import logs
from simnet.network import record_stream, records
from simnet.runner import execute
from simnet.scenario import load_scenario

SCENARIO: dict[str, Any] = {
    "name": "digest",
    "seed": 4242,
    "duration": 12.0,
    "world": {
        "kind": "walkers",
        "region": [0, 0, 30, 20],
        "n_walkers": 12,
        "appearance": {"separability": 1.0, "orientation_strength": 0.5},
    },
    "sensors": [
        {
            "id": "mast_w",
            "platform": {
                "kind": "mast",
                "pose": {"x": -4, "y": 10, "z": 6, "yaw": 0, "pitch": -22},
            },
            "camera": {"fps": 10, "width": 960, "height": 540, "hfov": 70},
            "detector": {"p_detect": 0.9, "box_noise": 0.05, "clutter_rate": 0.4},
        },
        {
            "id": "mast_e",
            "platform": {
                "kind": "mast",
                "pose": {"x": 34, "y": 10, "z": 6, "yaw": 180, "pitch": -22},
            },
            "camera": {"fps": 10, "width": 960, "height": 540, "hfov": 70, "offset": 0.03},
            "detector": {"p_detect": 0.9, "box_noise": 0.05, "clutter_rate": 0.4},
        },
        {
            "id": "drone",
            "platform": {
                "kind": "drone",
                "pose": {"x": 15, "y": 2, "z": 12, "yaw": 90, "pitch": -50},
                "mobility": {
                    "kind": "waypoints",
                    "waypoints": [[15, 2], [15, 18], [5, 10]],
                    "speed": 2.0,
                },
                "yaw_follows_heading": True,
            },
            "camera": {"fps": 5, "width": 960, "height": 720, "hfov": 80},
            "detector": {"p_detect": 0.85, "box_noise": 0.05, "clutter_rate": 0.2},
        },
    ],
    "network": {
        "topology": {"kind": "full"},
        "link": {
            "latency": 0.01,
            "jitter": {"kind": "uniform", "max": 0.01},
            "loss": {"kind": "bernoulli", "p": 0.1},
        },
    },
    # image frame explicit: the drone would otherwise track on the ground (issue 15's default)
    "tracker": {"id": "sort", "params": {"max_age": 5, "min_hits": 2}, "frame": "image"},
    "fusion": {
        "policy": "orientation",
        "period_frames": 10,
        "precision": "fp16",
        "bins": 6,
        "refresh_every": 3,
        "min_track_features": 3,
    },
    "output": {"world_rate": 5.0, "mot": True},
}

# Recorded before the scale work (issue 19). Tables in row order.
EXPECTED_TABLES = {
    "truth": "8519f14646d087d0e84885217144e36d9c174a28f4d3c3033603dbab53c1739f",
    "detections": "a85f886731d9ff2493f7d93a09710685119e2dabe9e29088ab5c2593f9d5e1d4",
    # tracks and messages re-recorded for issue 17 item 8: global labels are resolved from the
    # evidence in a canonical order (cost, keys), not first come first served, so labels and the
    # label-evidence messages they send changed where cannot-link refuses unions
    "tracks": "3217ef674ccfe46f25474e5e58e866e1274f37f441db29d2116a1f2472c68706",
    "messages": "fcaa144aa07f8a3b9837338fc855c0d19b48055e4bfa2d1440cac026d88bd268",
    "world": "ad7b7249bfa10406c936435870d2c3d6e3d9a1cc680e3f52277da2f79bfa4744",
    "platforms": "bad7301eae89c56b16fb6ab660e48589dfddb0caace4cbb911beb2993e9dde0a",
}
# Columns of the tables as recorded. Later work added columns (messages: ``via``, ``tx``;
# platforms: ``pitch``, ``roll`` and estimated poses) and changed platforms' ``yaw`` to degrees
# (issue 18): the digests are taken over the recorded columns, with yaw converted back to
# radians, so every value recorded then is still checked. The whole-output determinism of the
# new columns is checked by the same-seed tests.
RECORDED_COLUMNS = {
    "messages": ["id", "src", "dst", "kind", "bytes", "hops", "sent_at", "delivered_at",
                 "dropped_reason"],
    "platforms": ["time", "sensor", "x", "y", "z", "yaw"],
}  # fmt: skip


def recorded_view(name: str, df: pd.DataFrame) -> pd.DataFrame:
    """``df`` as the table was when its digest was recorded (see :data:`RECORDED_COLUMNS`)."""
    if name not in RECORDED_COLUMNS:
        return df
    view = df[RECORDED_COLUMNS[name]].copy()
    if name == "platforms":
        view["yaw"] = np.radians(view["yaw"].to_numpy(np.float64))
    return view


# cameras, multicam, multicam_online and fusion sections of metrics.json. Re-recorded on main
# (the unoptimised code) when multi-camera MT/PT/ML changed to count global persons
# (an intended change of their definition, not of the scale work).
# Re-recorded with tracks and messages for issue 17 item 8 (labels in canonical order).
EXPECTED_METRICS = "5b8bd4fa68368a89b775b543ed373bd2bf077702697552857874e88b0c1ed16d"
# mot/ and mot_global/ files
EXPECTED_MOT = "305a170b271bc8125031739708db9d9a14caa5f5fbcd46ab5182a7ab7a3c8cc8"


def table_digest(df: pd.DataFrame) -> str:
    """sha256 of a table's column names and values (strings as UTF-8, numbers as 8 bytes)."""
    h = hashlib.sha256()
    for name in df.columns:
        h.update(f"{name}\0".encode())
        col = df[name]
        if col.dtype.kind in "iub":
            h.update(col.to_numpy(np.int64).tobytes())
        elif col.dtype.kind == "f":
            h.update(col.to_numpy(np.float64).tobytes())
        else:
            h.update("\0".join("" if v is None else str(v) for v in col.tolist()).encode())
        h.update(b"\1")
    return h.hexdigest()


def metrics_digest(metrics: dict[str, Any]) -> str:
    """sha256 of the tracking sections of ``metrics.json`` (not ``network``, whose
    definitions are owned by the communication metrics)."""
    keep = {k: metrics[k] for k in ("cameras", "multicam", "multicam_online", "fusion")}
    return hashlib.sha256(json.dumps(keep, sort_keys=True).encode()).hexdigest()


def mot_digest(folder: Path) -> str:
    h = hashlib.sha256()
    for path in sorted(folder.glob("mot*/*.txt")):
        h.update(f"{path.parent.name}/{path.name}\0".encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def run_digests(tmp_path: Path, message_groups: int = 1) -> tuple[dict[str, str], str, str]:
    """Run :data:`SCENARIO` through ``simnet run``'s pipeline; digests of its outputs
    (the messages file checked to hold at least ``message_groups`` row groups)."""
    file = tmp_path / "digest.yaml"
    file.write_text(yaml.safe_dump(SCENARIO, sort_keys=False), encoding="utf-8")
    _, _, folder = execute(load_scenario(file), tmp_path / "run")
    assert pq.ParquetFile(folder / "messages.parquet").num_row_groups >= message_groups
    tables = {
        name: table_digest(recorded_view(name, pd.read_parquet(folder / f"{name}.parquet")))
        for name in EXPECTED_TABLES
    }
    metrics = json.loads((folder / "metrics.json").read_text(encoding="utf-8"))
    return tables, metrics_digest(metrics), mot_digest(folder)


@pytest.mark.parametrize("chunk_rows", [None, 97])
def test_outputs_match_stored_digest(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, chunk_rows: int | None
) -> None:
    """Streamed in 64 k-row chunks (one row group here) and in 97-row chunks (many row
    groups, frames split across them; the 64 messages from a window of 8 rows in 9-row
    groups): the same outputs."""
    groups = 1
    if chunk_rows is not None:
        monkeypatch.setattr(logs, "CHUNK_ROWS", chunk_rows)
        monkeypatch.setattr(records, "WINDOW_ROWS", 8)
        monkeypatch.setattr(record_stream, "ROW_GROUP_ROWS", 9)
        groups = 6
    tables, metrics, mot = run_digests(tmp_path, groups)
    assert tables == EXPECTED_TABLES
    assert metrics == EXPECTED_METRICS
    assert mot == EXPECTED_MOT


def test_digest_sees_a_one_value_change() -> None:
    df = pd.DataFrame({"camera": ["a", "b"], "frame": [1, 2], "x": [0.5, 1.5]})
    before = table_digest(df)
    df.loc[1, "x"] = np.nextafter(1.5, 2.0)
    assert table_digest(df) != before
    assert table_digest(df.astype({"camera": "category"})) == table_digest(df)


if __name__ == "__main__":  # print the digests of the current code (to record them)
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        print(json.dumps(run_digests(Path(tmp)), indent=2))
    pytest.main([__file__, "-q"])
