"""The RBPF trackers give the same bits as before the speed work of issue 19.

Each case runs one tracker over a fixed sequence and hashes, frame by frame, everything the
tracker reports (ids, boxes, detection indices) and its whole filter state (particle
weights and posteriors, hypothesis of each particle, the slot table, every in-use pool row
— Kalman means and covariances, labels, hits, misses, galleries — and the state of its
random stream; the pool rows by the slots that refer to them, not by where they are
stored). The digests below were recorded on the code before that work (main at
``bea1377``); a speed-up must reproduce them exactly, so it may reorder nothing that the
floating-point results or the random draws depend on.

Cases: the four paper presets on a synthetic scene of 50 walkers
(:func:`benchmarks.bench_trackers.synthetic_scene`; pos-ori also at 100, and the ``full``
and ``random`` galleries and the Gaussian spatial score there too) and on the first
300 frames of PETS09-S2L1 with public detections and the calibrated appearance
(:func:`tests.trackers.mot15_runs.load_sequence`), and the ground-plane pos-ori on the
drone scene of the ground SORT benchmark (:func:`benchmarks.bench_trackers.ground_scene`).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import pytest

from benchmarks.bench_trackers import ground_scene, synthetic_scene
from trackers import Detections, make_tracker
from trackers.base import Tracker
from trackers.rbpf import RBPFTracker

PRESETS = ("pos-ori", "pos-mean", "reid-ori", "reid-mean")
VARIANTS: dict[str, tuple[str, dict]] = {  # other galleries and the Gaussian spatial score
    "full": ("rbpf", {"gallery": "full", "budget": 12}),
    "random": ("rbpf", {"gallery": "random"}),
    "gaussian": ("pos-ori", {"spatial_score": "gaussian"}),
}
SYNTHETIC_FRAMES = 120
PETS_FRAMES = 300
GROUND_FRAMES = 60

DIGESTS: dict[str, str] = {
    "synthetic50/pos-ori": "c30b6a684bd9b31dd4aaa07e1217011340c941fe3f7e0a2cb3161ffea8b9a9a2",
    "synthetic50/pos-mean": "f6f3d9c96878773e724f96fe8bf78d067758709ce643aaf12325904a49e35614",
    "synthetic50/reid-ori": "27c9d719bf9cae8a7ed0a50bbfefda1e68b8f20d4e8f269a47304488939ccfdc",
    "synthetic50/reid-mean": "cd814ec0400a5fceeeb006d7d47ee675ab0b1ca0a87edc1279e9dd53de3764c8",
    "synthetic50/full": "4f2922835b8098d429ddb481a37e2c9da6507afc6c048aed21d5e466bd2ca4d1",
    "synthetic50/random": "0b480a37fd79bf18767c6db866ab18ffbdf297aa2a115be82d47cb3c1aedb5fc",
    "synthetic50/gaussian": "1eaf0a5a306bcef6dfe5d6de873a34c6ad33d311c448a7b9ae2b3ca137a0aa45",
    "synthetic100/pos-ori": "2c0785442ef632e00650da6d8f1801f05ad38135c15059826acf2deaddd3c554",
    "pets300/pos-ori": "592a5948e110ef60054d3dbdca8409626f62aaf69dd930c5c7492fd283eb9b5d",
    "pets300/pos-mean": "be569189804343223a45cf84ee9c781b6825c25189f45bc83aa375fd80294262",
    "pets300/reid-ori": "f685dc9b840796ae40c0d7dba1ee99a794e3420ed30c227e24554f3d594e7415",
    "pets300/reid-mean": "7029ba1cecdfcc1cbd47777a552bfe7948ff326836fc529a5ac6c900f4e528ea",
    "ground50/pos-ori": "1a3a3bac555f1f6d263bde97c62393ccc585440915aa60222b14eebc127cd810",
}


def _hash_state(h: hashlib._Hash, trk: RBPFTracker) -> None:
    """Fold the filter state of ``trk`` into ``h``, independently of where in its pool the
    tracks are stored: the slot table with pool rows renumbered in order of first reference
    (row-major), then those rows' contents in that order (rows no slot refers to are not
    state)."""
    state = trk._state
    pool, ref = state.pool, state.ref
    alive = ref >= 0
    held = ref[alive]
    uniq, first = np.unique(held, return_index=True)
    rows = uniq[first.argsort()]  # in order of first reference
    canon = np.full(max(pool.n, 1), -1, np.int64)
    canon[rows] = np.arange(len(rows))
    table = np.where(alive, canon[np.maximum(ref, 0)], -1)
    arrays = [trk._log_w, trk._log_post, trk._hyp, table]
    arrays += [getattr(pool, f)[rows] for f in ("x", "P", "label", "hits", "since")]
    arrays += [pool.gal[rows], pool.gal_n[rows], pool.bin_sq[rows]]
    for a in arrays:
        h.update(str(a.shape).encode())
        h.update(np.ascontiguousarray(a).tobytes())
    h.update(repr(trk.rng.bit_generator.state).encode())
    h.update(repr((trk._best, trk._next_label, trk._ids.mapping())).encode())


def run_digest(
    trk: Tracker, inner: RBPFTracker, frames: list[Detections], dt: float, views: list | None
) -> str:
    """SHA-256 of every frame's outputs and filter state of ``trk`` over ``frames``."""
    h = hashlib.sha256()
    for k, dets in enumerate(frames):
        if views is not None:
            trk.set_view(views[k])  # type: ignore[attr-defined]
        out = trk.step(dets, dt)
        for a in (out.track_ids, out.boxes, out.det_index):
            h.update(np.ascontiguousarray(a).tobytes())
        ground = getattr(trk, "reported_ground", None)  # the ground tracker's positions
        if ground is not None:
            h.update(np.ascontiguousarray(ground).tobytes())
        _hash_state(h, inner)
    return h.hexdigest()


def case_digest(case: str, data_root: Path | None) -> str:
    """Digest of one ``"<sequence>/<preset>"`` case."""
    seq, preset = case.split("/")
    preset, params = VARIANTS.get(preset, (preset, {}))
    rng = np.random.default_rng(0)
    views = None
    if seq.startswith("synthetic"):
        n = int(seq.removeprefix("synthetic"))
        frames, dt = synthetic_scene(n, SYNTHETIC_FRAMES, np.random.default_rng(n)), 1 / 30
    elif seq == "pets300":
        from tests.trackers.mot15_runs import load_sequence

        assert data_root is not None
        _, all_frames, dt = load_sequence(data_root / "mot15", "PETS09-S2L1")
        frames = all_frames[:PETS_FRAMES]
    else:
        frames, views = ground_scene(50, GROUND_FRAMES, np.random.default_rng(50))
        dt = 0.2
        trk = make_tracker(preset, rng=rng, frame="ground")
        return run_digest(trk, trk.inner, frames, dt, views)  # type: ignore[attr-defined]
    trk = make_tracker(preset, params, rng=rng)
    assert isinstance(trk, RBPFTracker)
    return run_digest(trk, trk, frames, dt, views)


@pytest.mark.parametrize("preset", PRESETS + tuple(VARIANTS))
def test_synthetic_scene_same_bits(preset: str) -> None:
    assert case_digest(f"synthetic50/{preset}", None) == DIGESTS[f"synthetic50/{preset}"]


@pytest.mark.parametrize("preset", PRESETS)
def test_pets_same_bits(data_root: Path, preset: str) -> None:
    assert case_digest(f"pets300/{preset}", data_root) == DIGESTS[f"pets300/{preset}"]


def test_synthetic_100_targets_same_bits() -> None:
    assert case_digest("synthetic100/pos-ori", None) == DIGESTS["synthetic100/pos-ori"]


def test_ground_rbpf_same_bits() -> None:
    assert case_digest("ground50/pos-ori", None) == DIGESTS["ground50/pos-ori"]


if __name__ == "__main__":  # print the digests of the code on the path (to record them)
    import os
    import time

    root = Path(os.environ.get("SIMNET_DATA", Path(__file__).resolve().parents[3] / "shared/data"))
    for name in DIGESTS:
        start = time.perf_counter()
        digest = case_digest(name, root)
        print(f'    "{name}": "{digest}",  # {time.perf_counter() - start:.1f} s')
