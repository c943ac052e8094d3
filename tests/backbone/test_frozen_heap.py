"""``frozen_heap``: objects built before a run are left out of garbage collection scans.

The checks run in a fresh interpreter: the permanent generation is process-wide, so in a
test worker another test's run (a sweep's worker thread, say) could hold a freeze of its
own while these run.
"""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

_CHECKS = """
import gc
from simnet.engine import frozen_heap

assert gc.get_freeze_count() == 0
kept = [[i] for i in range(1000)]  # tracked objects that exist before the block
with frozen_heap():
    assert gc.get_freeze_count() >= len(kept)
assert gc.get_freeze_count() == 0

gc.freeze()  # a caller's own freeze is left alone
before = gc.get_freeze_count()
with frozen_heap():
    assert gc.get_freeze_count() == before
assert gc.get_freeze_count() == before
gc.unfreeze()
assert gc.get_freeze_count() == 0
print("ok")
"""


def test_freezes_inside_releases_after_and_leaves_a_callers_freeze_alone() -> None:
    done = subprocess.run(
        [sys.executable, "-c", textwrap.dedent(_CHECKS)],
        cwd=REPO,
        env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "ok"
