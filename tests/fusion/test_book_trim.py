"""A node's track book holds the live tracks plus a window, and nothing the fusion reads
changes: the trimmed book selects the same tracks with the same galleries as a book that
keeps every track, and a run gives the same tables (final labels included)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from simnet import node as node_module
from simnet.engine import Simulation
from simnet.fusion import book as book_module
from simnet.fusion.book import MIN_TRIM, TrackBook
from simnet.node import track_hold_frames
from simnet.scenario import load_scenario
from tests.backbone.test_output_digest import SCENARIO
from trackers import make_tracker
from trackers.gallery import GallerySpec

SPEC = GallerySpec("orientation", 6, None, (-1.0, 1.0), 100)
FPS, LIFE, EVERY = 10.0, 23, 2  # a track every 2 frames, each matched for 23 frames
TTL, MAX_AGE = 1.5, 12  # the windows: seconds since last seen, frames since last update


def _stream(frames: int, trim: bool, check: bool = True):  # type: ignore[no-untyped-def]
    """Feed a book tracks born every EVERY frames, each seen on most frames of its life;
    per batch (every 5 frames) yield ``(frame, t, book, kept)`` where ``kept`` counts the
    tracks no trim may drop yet."""
    book = TrackBook(SPEC, np.random.default_rng(3))
    rng = np.random.default_rng(7)
    last: dict[int, tuple[int, float]] = {}
    for frame in range(1, frames + 1):
        t = (frame - 1) / FPS
        born = np.arange(max(1, (frame - LIFE) // EVERY), frame // EVERY + 1)
        ids = born[(frame - born * EVERY >= 0) & (frame - born * EVERY < LIFE)]
        ids = ids[rng.random(len(ids)) < 0.8].astype(np.int64)  # missed on some frames
        if len(ids):
            book.add(
                frame,
                t,
                ids,
                rng.uniform(0, 100, (len(ids), 4)),
                rng.standard_normal((len(ids), 16)).astype(np.float32),
                rng.uniform(-1.2, 1.2, len(ids)),
            )
            last.update({tid: (frame, t) for tid in ids.tolist()})
        if frame % 5 == 0:
            if trim:
                book.trim(t, TTL, frame, MAX_AGE)
            kept = sum(1 for f, s in last.values() if s >= t - TTL or frame - f <= MAX_AGE)
            yield frame, t, book, kept


def _selected(book: TrackBook, frame: int, t: float) -> dict[str, np.ndarray]:
    """What the fusion reads: active tracks and tracks seen within the TTL."""
    n = len(book)
    out = {}
    for name, rows in (
        ("active", book.active_rows(frame, MAX_AGE)),
        ("recent", np.flatnonzero(book.last_seen[:n] >= t - TTL)),
    ):
        bins, counts = book.bins(rows)
        out[f"{name}_ids"] = book.ids[rows]
        out[f"{name}_bins"], out[f"{name}_counts"] = bins, counts
        out[f"{name}_n"] = book.n_features(rows)
        for col in ("first_seen", "last_seen", "last_frame", "boxes"):
            out[f"{name}_{col}"] = getattr(book, col)[rows]
    return out


def test_book_stays_bounded_over_a_long_stream() -> None:
    tracks = 0
    for frame, _t, book, kept in _stream(6000, trim=True):
        tracks = frame // EVERY
        # a trim compacts once MIN_TRIM rows and a quarter of the book are droppable
        assert len(book) <= max(kept + MIN_TRIM, math.ceil(4 * kept / 3))
        assert book._cap <= 4 * max(len(book), 16) + 2 * MIN_TRIM
    assert tracks == 3000 and len(book) < 150 and book.revived == 0
    assert len(book.retired_ids) + len(book) == tracks
    assert np.all(np.diff(book.retired_ids) > 0)


def test_trimmed_book_reads_like_a_full_book() -> None:
    full_book, trimmed_book = _stream(1500, trim=False), _stream(1500, trim=True)
    for (frame, t, full, _), (_, _, trimmed, _) in zip(full_book, trimmed_book, strict=True):
        a, b = _selected(full, frame, t), _selected(trimmed, frame, t)
        assert a.keys() == b.keys()
        for key in a:
            np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    assert len(trimmed) < len(full) / 5


def test_a_dropped_track_coming_back_keeps_its_first_sighting() -> None:
    book = TrackBook(SPEC, np.random.default_rng(0))
    feats = np.ones((1, 4), np.float32)
    for frame in range(1, 101):  # track 1 on frames 1-3, then tracks 2..98 one frame each
        tid = 1 if frame <= 3 else frame - 2
        book.add(frame, frame / 10.0, np.array([tid]), np.zeros((1, 4)), feats, np.zeros(1))
    assert len(book.trim(10.0, 1.0, 100, 40)) == 0  # 57 droppable: fewer than MIN_TRIM
    gone = book.trim(10.0, 1.0, 100, 5)
    assert gone.tolist() == list(range(1, 88))  # last seen before 9.0 s and frame 95
    assert book.ids[: len(book)].tolist() == list(range(88, 99))
    assert book.last_frame[: len(book)].tolist() == list(range(90, 101))
    book.add(101, 10.1, np.array([1]), np.zeros((1, 4)), feats, np.zeros(1))
    row = book.rows[1]
    assert row == 11 and book.first_seen[row] == pytest.approx(0.1) and book.revived == 1
    assert book.n_features(np.array([row])).tolist() == [1]  # a new gallery


def test_hold_frames_of_the_trackers() -> None:
    sort = make_tracker("sort", {"max_age": 5})
    assert track_hold_frames(sort, 0.1, keep_state=False) == 7
    assert track_hold_frames(sort, 0.1, keep_state=True) is None
    ground = make_tracker("sort", {"max_coast": 3.0}, frame="ground")
    assert track_hold_frames(ground, 0.2, keep_state=False) == 17
    assert track_hold_frames(make_tracker("none", {}), 0.1, keep_state=False) is None


def _run_tables(tmp_path: Path, name: str) -> dict[str, pd.DataFrame]:
    sc = {**SCENARIO, "fusion": {**SCENARIO["fusion"], "cache_ttl_s": 1.0, "max_track_age": 5}}
    file = tmp_path / f"{name}.yaml"
    file.write_text(yaml.safe_dump(sc, sort_keys=False), encoding="utf-8")
    sim = Simulation(load_scenario(file))
    result = sim.run()
    dropped = sum(len(n.agent.book.retired_ids) for n in sim.nodes)
    return {**result.tables, "dropped": pd.DataFrame({"n": [dropped]})}


def test_run_with_trimmed_books_gives_the_same_tables(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(book_module, "MIN_TRIM", 1)
    trimmed = _run_tables(tmp_path, "trimmed")
    monkeypatch.setattr(node_module, "track_hold_frames", lambda *_a: None)  # never trims
    kept = _run_tables(tmp_path, "kept")
    assert int(trimmed["dropped"]["n"][0]) > 10 and int(kept["dropped"]["n"][0]) == 0
    for name in ("tracks", "messages", "detections"):
        pd.testing.assert_frame_equal(trimmed[name], kept[name])
    assert (trimmed["tracks"]["final_global_id"] != trimmed["tracks"]["track_id"]).any()
