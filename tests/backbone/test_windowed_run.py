"""A simulated run scored in small windows of frames gives the stored metrics digest.

:func:`simnet.metrics.run_metrics` reads each camera's streamed rows in batches and scores
them in windows (:mod:`analysis.camera_stream`); with windows of about 97 rows (a few frames
each, cut mid-sequence, frames split across Parquet row groups too) the tracking sections of
``metrics.json`` must hash to the digest recorded for the whole-sequence code, and the MOT
files, written window by window, to theirs.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pandas as pd
import pytest

from analysis.windows import frame_windows
from simnet import logs, metrics, outputs
from tests.backbone.test_output_digest import EXPECTED_METRICS, EXPECTED_MOT, run_digests


def test_small_windows_give_the_stored_metrics(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(metrics, "WINDOW_ROWS", 97)
    monkeypatch.setattr(logs, "CHUNK_ROWS", 211)
    sizes: list[int] = []

    def counted(*args: Any, **kwargs: Any) -> Iterator[tuple[pd.DataFrame, pd.DataFrame]]:
        for truth, tracks in frame_windows(*args, **kwargs):
            sizes.append(len(truth) + len(tracks))
            yield truth, tracks

    monkeypatch.setattr(metrics, "frame_windows", counted)
    monkeypatch.setattr(outputs, "WINDOW_ROWS", 53)  # MOT files written window by window
    _, digest, mot = run_digests(tmp_path)
    assert digest == EXPECTED_METRICS
    assert mot == EXPECTED_MOT
    # three cameras, two passes, a few hundred rows per camera and stream: many windows
    assert len(sizes) > 60
    assert max(sizes) < 2 * (97 + 211)
