"""The results store of a sweep: one SQLite file, written only by the driver.

Tables:

``runs``
    One row per finished run (status ``ok`` or ``failed``), keyed by the run key:
    ``key, idx, variant, params (JSON {swept key: value}), seed, status, error, attempts,
    metrics (JSON {column: float}, see :mod:`simnet.sweep.summary`), wall_time_s, worker,
    session, finished_at, run_dir`` (relative to the sweep folder).
``sessions``
    One row per invocation of the driver: ``id, started_at, sweep_file, planned, todo,
    executor``.
``meta``
    ``name → value``: the sweep name, swept axes and variants (JSON), simnet version.

Each row is committed as soon as its run finishes (WAL journal), so a killed driver
loses only the runs that were in flight. Floats are stored as JSON ``repr`` text, so
they read back bit for bit (NaN included).
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Iterator
from contextlib import closing
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from simnet.errors import InputError

STORE_NAME = "results.sqlite"

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (name TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS sessions (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    started_at TEXT NOT NULL,
    sweep_file TEXT NOT NULL,
    planned INTEGER NOT NULL,
    todo INTEGER NOT NULL,
    executor TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS runs (
    key TEXT PRIMARY KEY,
    idx INTEGER NOT NULL,
    variant TEXT,
    params TEXT NOT NULL,
    seed INTEGER NOT NULL,
    status TEXT NOT NULL CHECK (status IN ('ok', 'failed')),
    error TEXT NOT NULL,
    attempts INTEGER NOT NULL,
    metrics TEXT NOT NULL,
    wall_time_s REAL NOT NULL,
    worker TEXT NOT NULL,
    session INTEGER NOT NULL,
    finished_at TEXT NOT NULL,
    run_dir TEXT NOT NULL
);
"""

RUN_COLUMNS = (
    "key",
    "idx",
    "variant",
    "params",
    "seed",
    "status",
    "error",
    "attempts",
    "metrics",
    "wall_time_s",
    "worker",
    "session",
    "finished_at",
    "run_dir",
)


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="milliseconds")


class ResultStore:
    """The SQLite results store of one sweep folder.

    Parameters
    ----------
    path : Path
        The database file (created with its tables if missing).
    readonly : bool
        Open an existing store for reading only.
    """

    def __init__(self, path: Path, readonly: bool = False) -> None:
        self.path = Path(path)
        if readonly:
            if not self.path.is_file():
                raise InputError(f"not a sweep folder (no {self.path.name})", self.path.parent)
            uri = f"file:{self.path.resolve()}?mode=ro"
            self._db = sqlite3.connect(uri, uri=True, timeout=30)
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._db = sqlite3.connect(self.path, timeout=30)
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=NORMAL")
            self._db.executescript(_SCHEMA)
            self._db.commit()

    def close(self) -> None:
        """Close the connection."""
        self._db.close()

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --- metadata and sessions ------------------------------------------------------------

    def set_meta(self, values: dict[str, Any]) -> None:
        """Store ``name → value`` (values JSON-encoded)."""
        rows = [(k, json.dumps(v, sort_keys=True)) for k, v in values.items()]
        self._db.executemany("INSERT OR REPLACE INTO meta (name, value) VALUES (?, ?)", rows)
        self._db.commit()

    def meta(self) -> dict[str, Any]:
        """Every stored ``name → value``."""
        rows = self._db.execute("SELECT name, value FROM meta").fetchall()
        return {name: json.loads(value) for name, value in rows}

    def begin_session(self, sweep_file: str, planned: int, todo: int, executor: str) -> int:
        """Record an invocation of the driver; returns its id (1, 2, …)."""
        cur = self._db.execute(
            "INSERT INTO sessions (started_at, sweep_file, planned, todo, executor) "
            "VALUES (?, ?, ?, ?, ?)",
            (_now(), sweep_file, planned, todo, executor),
        )
        self._db.commit()
        return int(cur.lastrowid or 0)

    # --- runs -----------------------------------------------------------------------------

    def finished(self) -> dict[str, str]:
        """Key → status (``ok`` or ``failed``) of every recorded run."""
        return dict(self._db.execute("SELECT key, status FROM runs").fetchall())

    def record(self, row: dict[str, Any]) -> None:
        """Insert (or replace) the row of one finished run and commit it.

        Parameters
        ----------
        row : dict
            Every column of :data:`RUN_COLUMNS` except ``finished_at``; ``params`` and
            ``metrics`` as Python mappings.
        """
        values = dict(row)
        values["params"] = json.dumps(values["params"], sort_keys=True, allow_nan=True)
        values["metrics"] = json.dumps(values["metrics"], sort_keys=True, allow_nan=True)
        values["finished_at"] = _now()
        names = ", ".join(RUN_COLUMNS)
        marks = ", ".join("?" for _ in RUN_COLUMNS)
        self._db.execute(
            f"INSERT OR REPLACE INTO runs ({names}) VALUES ({marks})",
            [values[c] for c in RUN_COLUMNS],
        )
        self._db.commit()

    def rows(self) -> Iterator[dict[str, Any]]:
        """Every recorded run as a dict (``params`` and ``metrics`` decoded), by key."""
        names = ", ".join(RUN_COLUMNS)
        with closing(self._db.execute(f"SELECT {names} FROM runs ORDER BY key")) as cur:
            for values in cur:
                row = dict(zip(RUN_COLUMNS, values, strict=True))
                row["params"] = json.loads(row["params"])
                row["metrics"] = json.loads(row["metrics"])
                yield row

    def sessions(self) -> list[dict[str, Any]]:
        """Every recorded invocation, oldest first."""
        cur = self._db.execute("SELECT * FROM sessions ORDER BY id")
        names = [d[0] for d in cur.description]
        return [dict(zip(names, r, strict=True)) for r in cur.fetchall()]
