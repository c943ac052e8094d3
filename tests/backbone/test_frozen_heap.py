"""``frozen_heap``: objects built before a run are left out of garbage collection scans."""

from __future__ import annotations

import gc

from simnet.engine import RUN_GC_THRESHOLD, frozen_heap


def test_freezes_inside_and_releases_after() -> None:
    assert gc.get_freeze_count() == 0
    before = gc.get_threshold()
    kept = [[i] for i in range(1000)]  # tracked objects that exist before the block
    with frozen_heap():
        assert gc.get_freeze_count() >= len(kept)
        assert gc.get_threshold() == (max(before[0], RUN_GC_THRESHOLD), *before[1:])
    assert gc.get_freeze_count() == 0
    assert gc.get_threshold() == before


def test_leaves_a_callers_freeze_alone() -> None:
    gc.freeze()
    try:
        before = gc.get_freeze_count()
        with frozen_heap():
            assert gc.get_freeze_count() == before
        assert gc.get_freeze_count() == before  # not unfrozen by the block
    finally:
        gc.unfreeze()
