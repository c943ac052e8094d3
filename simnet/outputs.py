"""Writing a run folder atomically: a temporary folder renamed on success."""

from __future__ import annotations

import json
import os
import platform
import shutil
import subprocess
import tempfile
from collections.abc import Mapping
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from analysis.windows import WINDOW_ROWS, stream_windows
from simnet.engine import RunResult
from simnet.logs import TableStore
from simnet.scenario import LoadedScenario
from simnet.targets import user_dir_mode

TABLES = ("truth", "detections", "tracks", "messages", "world", "platforms")
_PACKAGES = ("simnet", "numpy", "scipy", "simpy", "networkx", "pandas", "pyarrow", "pydantic")


def package_versions() -> dict[str, str]:
    """Versions of the packages that determine a run's result."""
    out = {"python": platform.python_version()}
    for name in _PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def git_commit() -> str | None:
    """The commit of the simnet source tree, if it is a git checkout."""
    here = Path(__file__).resolve().parent
    try:
        proc = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    return proc.stdout.strip() or None if proc.returncode == 0 else None


def write_table(df: pd.DataFrame, path: Path) -> None:
    """Parquet with no index and stable metadata (byte-identical for identical data)."""
    table = pa.Table.from_pandas(df, preserve_index=False)
    pq.write_table(table, path, compression="zstd")


MOT_COLUMNS = ["frame", "left", "top", "width", "height"]


def write_mot(tracks: pd.DataFrame, folder: Path, cameras: list[str], id_column: str) -> None:
    """One MOTChallenge file per camera: ``frame,id,left,top,width,height,1,-1,-1,-1``."""
    folder.mkdir(parents=True, exist_ok=True)
    if len(tracks) == 0:
        for cam in cameras:
            (folder / f"{cam}.txt").write_bytes(b"")
        return
    for cam in cameras:
        _write_mot_file(tracks[tracks["camera"] == cam], folder / f"{cam}.txt", id_column)


def write_mot_from_store(
    tables: Mapping[str, pd.DataFrame], folders: dict[str, Path], cameras: list[str]
) -> None:
    """MOTChallenge files of each id column in ``folders`` (column → folder), camera by camera.

    With streamed tables (:class:`~simnet.logs.TableStore`) only one camera's track rows are
    read at a time.
    """
    if not isinstance(tables, TableStore):
        for column, folder in folders.items():
            write_mot(tables["tracks"], folder, cameras, column)
        return
    present = set(tables.cameras("tracks"))
    columns = [*MOT_COLUMNS, *folders]
    for cam in cameras:
        paths = {column: folder / f"{cam}.txt" for column, folder in folders.items()}
        for folder in folders.values():
            folder.mkdir(parents=True, exist_ok=True)
        if cam not in present:
            for path in paths.values():
                path.write_bytes(b"")
            continue
        # windows of whole frames: sorting each by (frame, id) sorts the file, a window at
        # a time (rows are in frame order in the table)
        batches = tables.batches("tracks", columns, cam, WINDOW_ROWS)
        handles = {c: path.open("w", encoding="utf-8") for c, path in paths.items()}
        try:
            for (rows,) in stream_windows({f"tracks of {cam}": batches}, rows=WINDOW_ROWS):
                for column, fh in handles.items():
                    _append_mot_rows(rows, fh, column)
        finally:
            for fh in handles.values():
                fh.close()


def _append_mot_rows(tracks: pd.DataFrame, fh: Any, id_column: str) -> None:
    """MOTChallenge lines of some whole frames' track rows, sorted by (frame, id)."""
    if len(tracks) == 0:
        return
    rows = tracks.sort_values(["frame", id_column], kind="stable")
    arr = np.column_stack(
        [rows["frame"], rows[id_column], rows["left"], rows["top"], rows["width"], rows["height"]]
    )
    np.savetxt(fh, arr, fmt="%d,%d,%.3f,%.3f,%.3f,%.3f,1,-1,-1,-1")


def _write_mot_file(tracks: pd.DataFrame, path: Path, id_column: str) -> None:
    """One camera's MOTChallenge file from its track rows (in table order)."""
    with path.open("w", encoding="utf-8") as fh:
        _append_mot_rows(tracks, fh, id_column)


def write_run(
    result: RunResult,
    loaded: LoadedScenario,
    out_dir: Path,
    metrics: dict[str, Any],
) -> Path:
    """Write every output of ``result`` into ``out_dir`` (replacing it), atomically.

    The files are first written into a temporary sibling folder, which is renamed
    to ``out_dir`` only once complete; a failure leaves no partial folder. Tables the run
    streamed to Parquet already (:class:`~simnet.logs.TableStore`) are moved, not rewritten,
    and the store then points at their final place.
    """
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.tmp-", dir=out_dir.parent))
    os.chmod(tmp, user_dir_mode())  # mkdtemp makes 0700; a run folder follows the umask
    try:
        _write_contents(result, loaded, tmp, metrics)
        if out_dir.exists():
            trash = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old-", dir=out_dir.parent))
            os.replace(out_dir, trash / "old")
            os.replace(tmp, out_dir)
            shutil.rmtree(trash, ignore_errors=True)
        else:
            os.replace(tmp, out_dir)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    if isinstance(result.tables, TableStore):
        for name in result.tables.files:
            result.tables.files[name] = out_dir / f"{name}.parquet"
    return out_dir


def _write_contents(
    result: RunResult, loaded: LoadedScenario, folder: Path, metrics: dict[str, Any]
) -> None:
    sc = result.scenario
    (folder / "scenario.yaml").write_text(sc.resolved_yaml(), encoding="utf-8")
    tables = result.tables
    files = tables.files if isinstance(tables, TableStore) else {}
    cameras = [s.id for s in sc.sensors]
    if sc.output.mot:
        mot = {"track_id": folder / "mot", "global_id": folder / "mot_global"}
        write_mot_from_store(tables, mot, cameras)
    names = (*TABLES, "ground") if "ground" in list(tables) else TABLES
    rows = {name: _rows(tables, name) for name in TABLES}
    for name in names:
        if name in files:
            os.replace(files[name], folder / f"{name}.parquet")
            files[name] = folder / f"{name}.parquet"
        else:
            write_table(tables[name], folder / f"{name}.parquet")
    with (folder / "metrics.json").open("w", encoding="utf-8") as fh:
        json.dump(metrics, fh, indent=2, sort_keys=True, default=_json_default)
        fh.write("\n")
    manifest = {
        "scenario": sc.name,
        "scenario_file": str(loaded.file),
        "base_dir": str(loaded.base_dir),
        "seed": sc.seed,
        "duration_s": sc.duration,
        "wall_time_s": round(result.wall_time, 4),
        "created": datetime.now(UTC).isoformat(timespec="seconds"),
        "git_commit": git_commit(),
        "versions": package_versions(),
        "platform": platform.platform(),
        "rows": rows,
        "node_stats": result.node_stats,
    }
    with (folder / "manifest.json").open("w", encoding="utf-8") as fh:
        json.dump(manifest, fh, indent=2, default=_json_default)
        fh.write("\n")


def _rows(tables: Mapping[str, pd.DataFrame], name: str) -> int:
    return tables.rows(name) if isinstance(tables, TableStore) else len(tables[name])


def _json_default(obj: Any) -> Any:
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.floating):
        v = float(obj)
        return None if not np.isfinite(v) else v
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")
