"""The RBPF trackers give the same bits as before the speed work of issue 19.

Each case runs one tracker over a fixed sequence and hashes, frame by frame, everything the
tracker reports (ids, boxes, detection indices) and its whole filter state (particle
weights and posteriors, hypothesis of each particle, the slot table, every in-use pool row
— Kalman means and covariances, labels, hits, misses, galleries — and the state of its
random stream). The digests below were recorded on the code before that work (main at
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
    "synthetic50/pos-ori": "1a355f0f6925e4fa109060753e741f11658c63bfdb59017c0723fcde27f9b9a4",
    "synthetic50/pos-mean": "8f1c245a2607d642fac51ded1add520fa53ad27710bbf53bd950af65b656229e",
    "synthetic50/reid-ori": "84b22b99d8a098ac93ef33a1dfa6acb27f94d3897d08fe2d18c2b971492f3535",
    "synthetic50/reid-mean": "a2ebc56778f205dfb82f9312833ffbffc17db5547baee8343b353b37f4fd25fa",
    "synthetic50/full": "dc244ccfacac7064d39a7eeca94728b9c4a71b18a49e8753acbeb8ab29081ce9",
    "synthetic50/random": "cec9e26319207bdbc29a3b69a2b5a5bc79f22de7e745d370e74ec9ba69e2c5a5",
    "synthetic50/gaussian": "8db97e0d892911a57f5e504edb43aadf3d1b20bb626111a6402eed369d5984dc",
    "synthetic100/pos-ori": "00f341b5dc85da039ffc54aff6059ef9fe9818e12fe27f4a858a0b390c8ab65c",
    "pets300/pos-ori": "547d1b996af2baf0425b040d8a7b356fcbaa4aeb3d316dd5da53434c72823357",
    "pets300/pos-mean": "ccd354eda557e3e58638676c17283434195504b71cb7eba20375d42a4aaa5b97",
    "pets300/reid-ori": "351a1f070f20c99a89d94ff5dff9b323542b34d9ae219c54cc7f11e0f873dfd3",
    "pets300/reid-mean": "698cee92d76f93616806c7083c9584261ea6dcdb43f598923f4c8885f0c5e84b",
    "ground50/pos-ori": "be43e8830aaa1b44718bda038f7c8cb46bbe2faf1f76b1ff123a03708c9d86a6",
}


def _hash_state(h: hashlib._Hash, trk: RBPFTracker) -> None:
    """Fold the filter state of ``trk`` into ``h``."""
    state = trk._state
    pool, n = state.pool, state.pool.n
    arrays = [trk._log_w, trk._log_post, trk._hyp, state.ref]
    arrays += [getattr(pool, f)[:n] for f in ("x", "P", "label", "hits", "since")]
    arrays += [pool.gal[:n], pool.gal_n[:n], pool.bin_sq[:n]]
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
