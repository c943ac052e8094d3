"""Tracker speed: frames/s on PETS09-S2L1 public detections, RBPF cost vs number of targets.

Figures (``run() -> dict``):

- ``pets_fps``: frames per second of ``sort``, ``appearance`` and ``rbpf`` (20 particles,
  ``pos-ori``) on the 795 frames of PETS09-S2L1 ``det/det.txt`` (with the tests' calibrated
  128-D appearance and keypoints), best of ``repeats`` runs; ``None`` without the data;
- ``rbpf_over_sort``: the ratio of their per-frame times (goal <= 2);
- ``rbpf_ms_per_frame``: mean per-frame time of ``rbpf`` (pos-ori, 20 particles) on
  synthetic scenes of 10, 50 and 100 walkers (:func:`synthetic_scene`, 150 timed frames
  after 50 untimed warm-up frames, best of ``repeats`` runs; goal < 15 ms at 100);
- ``sort_ms_per_frame_synthetic``: the same for the project's SORT (``make_tracker("sort")``)
  on the *same* frames with the same warm-up, its runs alternated with RBPF's;
- ``rbpf_over_sort_by_targets``: their ratio at 10, 50 and 100 walkers, from one run of
  this benchmark (issue 19 goal: <= 2 at each);
- ``rbpf_hypotheses``: mean number of distinct stored hypotheses in those runs;
- ``rbpf_cpu_ms_per_frame`` / ``sort_cpu_ms_per_frame_synthetic`` /
  ``rbpf_over_sort_cpu_by_targets``: the same comparison by the least load-sensitive
  measure, the CPU time (``time.process_time``) of each frame's step, its minimum over 5
  alternated runs of each tracker, averaged over the timed frames;
- ``ground_sort_ms_per_frame`` / ``image_sort_ms_per_frame`` / ``ground_over_image_sort``:
  per-frame time of the ground-plane SORT (back-projection through the pose included) and
  of the image-plane SORT on the same detections of 10, 50 and 100 walkers seen by a
  moving drone (goal: ratio <= 1.5), best of 7 runs each, the two trackers' runs
  alternated.

Run as ``python benchmarks/bench_trackers.py`` (from the repository root). BLAS threading is
pinned to one thread when this file is the entry point: on a shared machine OpenBLAS threads
make the small matrix products of a tracker several times slower.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

if __name__ == "__main__":
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import numpy as np

from trackers import Detections, make_tracker

REPO = Path(__file__).resolve().parents[1]


def _data_root() -> Path | None:
    env = os.environ.get("SIMNET_DATA")
    root = Path(env) if env else REPO.parent / "shared" / "data"
    return root if (root / "mot15" / "PETS09-S2L1").is_dir() else None


def _pets_frames(root: Path) -> tuple[list[Detections], float]:
    from tests.trackers.mot15_runs import load_sequence

    _, frames, dt = load_sequence(root / "mot15", "PETS09-S2L1")
    return frames, dt


def _time_run(name: str, frames: list[Detections], dt: float, repeats: int) -> float:
    """Best wall time (s) of ``repeats`` full runs of tracker ``name`` over ``frames``."""
    best = np.inf
    for rep in range(repeats):
        tracker = make_tracker(name, rng=np.random.default_rng(rep))
        start = time.perf_counter()
        for dets in frames:
            tracker.step(dets, dt)
        best = min(best, time.perf_counter() - start)
    return float(best)


def synthetic_scene(
    n_targets: int, n_frames: int, rng: np.random.Generator, dim: int = 128
) -> list[Detections]:
    """Walkers bouncing in a 1920×1080 image at 30 fps, detected with probability 0.9.

    Boxes are 0.4h × h with h in [80, 200] px, box noise 2 px; features are unit identity
    vectors plus noise; keypoints give an S2T ratio following the vertical walking direction.
    """
    size = np.array([1920.0, 1080.0])
    h = rng.uniform(80.0, 200.0, n_targets)
    pos = rng.uniform(0.0, 1.0, (n_targets, 2)) * (size - np.c_[0.4 * h, h]) + 0.0
    vel = rng.normal(0.0, 1.5, (n_targets, 2)) * h[:, None] / 2
    ident = rng.normal(size=(n_targets, dim))
    ident /= np.linalg.norm(ident, axis=1, keepdims=True)
    frames = []
    for _ in range(n_frames):
        pos += vel / 30.0
        hi = size - np.c_[0.4 * h, h]
        vel = np.where((pos < 0) | (pos > hi), -vel, vel)
        pos = np.clip(pos, 0.0, hi)
        seen = rng.random(n_targets) < 0.9
        boxes = np.c_[pos, 0.4 * h, h][seen] + rng.normal(0.0, 2.0, (seen.sum(), 4))
        feats = ident[seen] + 0.3 * rng.normal(size=(seen.sum(), dim)) / np.sqrt(dim)
        feats /= np.linalg.norm(feats, axis=1, keepdims=True)
        kps = _keypoints(boxes, np.sign(-vel[seen, 1]) * 0.6)
        frames.append(Detections(boxes, np.full(len(boxes), 0.9), feats.astype(np.float32), kps))
    return frames


def _keypoints(boxes: np.ndarray, s2t: np.ndarray) -> np.ndarray:
    left, top, w, h = boxes.T
    half = s2t * 0.3 * h / 2
    kps = np.ones((len(boxes), 4, 3))
    cx = left + w / 2
    kps[:, 0, 0], kps[:, 1, 0], kps[:, 2, 0], kps[:, 3, 0] = (
        cx + half,
        cx - half,
        cx + half,
        cx - half,
    )
    kps[:, :2, 1] = (top + 0.2 * h)[:, None]
    kps[:, 2:, 1] = (top + 0.5 * h)[:, None]
    return kps


def _timed_steps(
    name: str, frames: list[Detections], warmup: int, dt: float = 1 / 30
) -> tuple[float, float]:
    """One run of tracker ``name`` (rng seeded 0): mean ms per frame over ``frames[warmup:]``
    after ``warmup`` untimed frames, and the mean number of stored hypotheses (RBPF; 0
    otherwise) over the timed frames."""
    tracker = make_tracker(name, rng=np.random.default_rng(0))
    for dets in frames[:warmup]:
        tracker.step(dets, dt)
    hyp = 0
    elapsed = 0.0
    for dets in frames[warmup:]:
        start = time.perf_counter()
        tracker.step(dets, dt)
        elapsed += time.perf_counter() - start
        hyp += getattr(tracker, "n_hypotheses", 0)
    n = len(frames) - warmup
    return 1000.0 * elapsed / n, hyp / n


def _rbpf_cost(
    n_targets: int, n_frames: int = 150, warmup: int = 50, repeats: int = 3
) -> tuple[float, float, float]:
    """RBPF (pos-ori) and SORT on the same synthetic frames of ``n_targets`` walkers.

    Returns the best-of-``repeats`` ms per frame of RBPF and of SORT (same frames, same
    warm-up, runs alternated so both see the same machine load) and RBPF's mean number of
    hypotheses.
    """
    frames = synthetic_scene(n_targets, n_frames + warmup, np.random.default_rng(n_targets))
    rbpf, sort, hyp = np.inf, np.inf, 0.0
    for _ in range(repeats):
        ms, hyp = _timed_steps("pos-ori", frames, warmup)
        rbpf = min(rbpf, ms)
        sort = min(sort, _timed_steps("sort", frames, warmup)[0])
    return rbpf, sort, hyp


def _frame_cpu_times(
    name: str, frames: list[Detections], warmup: int, dt: float = 1 / 30
) -> np.ndarray:
    """CPU seconds (``time.process_time``) of each step ``(len(frames) - warmup,)`` of
    tracker ``name`` (rng seeded 0) after ``warmup`` untimed frames."""
    tracker = make_tracker(name, rng=np.random.default_rng(0))
    for dets in frames[:warmup]:
        tracker.step(dets, dt)
    out = np.empty(len(frames) - warmup)
    for k, dets in enumerate(frames[warmup:]):
        start = time.process_time()
        tracker.step(dets, dt)
        out[k] = time.process_time() - start
    return out


def _rbpf_cpu_cost(
    n_targets: int, n_frames: int = 150, warmup: int = 50, repeats: int = 5
) -> tuple[float, float]:
    """RBPF (pos-ori) and SORT on the frames of :func:`_rbpf_cost`: ms of CPU per frame,
    each frame's minimum over ``repeats`` alternated runs, averaged over the frames."""
    frames = synthetic_scene(n_targets, n_frames + warmup, np.random.default_rng(n_targets))
    rbpf, sort = [], []
    for _ in range(repeats):
        rbpf.append(_frame_cpu_times("pos-ori", frames, warmup))
        sort.append(_frame_cpu_times("sort", frames, warmup))
    return 1000.0 * float(np.min(rbpf, axis=0).mean()), 1000.0 * float(np.min(sort, axis=0).mean())


def ground_scene(
    n_targets: int, n_frames: int, rng: np.random.Generator
) -> tuple[list[Detections], list]:
    """Walkers in a 36 m x 30 m patch seen by a drone at 25 m (pitch -60 degrees) flying
    at 2 m/s, 5 fps: exact cylinder boxes plus 2 % noise, detection probability 0.9, and
    the per-frame camera views."""
    from simnet.platform import Pose
    from simnet.sensing.camera import Intrinsics, project_people
    from trackers.ground_camera import CameraView

    intr = Intrinsics.from_fov(1280, 960, np.radians(90))
    xy = np.column_stack([rng.uniform(0, 36, n_targets), rng.uniform(-15, 15, n_targets)])
    vel = rng.normal(0, 0.8, (n_targets, 2))
    frames, views = [], []
    for k in range(n_frames):
        pose = Pose(-8.0 + 0.4 * k, 0.0, 25.0, 0.0, np.radians(-60), 0.0)
        xy = xy + vel * 0.2
        proj = project_people(xy, np.full(n_targets, 1.75), np.full(n_targets, 0.5), pose, intr)
        boxes = proj.boxes[rng.random(len(proj.boxes)) < 0.9]
        boxes = boxes + rng.normal(0, 0.02, boxes.shape) * boxes[:, 3:4]
        frames.append(Detections(boxes, np.full(len(boxes), 0.9)))
        views.append(
            CameraView(
                pose.position,
                pose.yaw,
                pose.pitch,
                pose.roll,
                intr.focal,
                intr.cx,
                intr.cy,
                intr.width,
                intr.height,
                time=0.2 * k,
            )
        )
    return frames, views


def _sort_cost(
    n_targets: int, n_frames: int = 150, warmup: int = 20, repeats: int = 7
) -> tuple[float, float]:
    """Per-frame ms of the ground and the image SORT on the same ground scene: best of
    ``repeats`` runs each, the two trackers' runs alternated so both see the same load."""
    frames, views = ground_scene(n_targets, n_frames + warmup, np.random.default_rng(n_targets))
    best = {"ground": np.inf, "image": np.inf}
    for _ in range(repeats):
        for frame in ("ground", "image"):
            tracker = make_tracker("sort", {"max_age": 4, "min_hits": 2}, frame=frame)
            elapsed = 0.0
            for i, (dets, view) in enumerate(zip(frames, views, strict=True)):
                start = time.perf_counter()
                if frame == "ground":
                    tracker.set_view(view)  # type: ignore[attr-defined]
                tracker.step(dets, 0.2)
                if i >= warmup:
                    elapsed += time.perf_counter() - start
            best[frame] = min(best[frame], elapsed)
    return 1000.0 * best["ground"] / n_frames, 1000.0 * best["image"] / n_frames


def run(repeats: int = 3) -> dict:
    """All tracker figures (see the module docstring)."""
    out: dict = {"blas_threads_env": os.environ.get("OPENBLAS_NUM_THREADS")}
    root = _data_root()
    if root is None:
        out["pets_fps"] = None
        out["rbpf_over_sort"] = None
    else:
        frames, dt = _pets_frames(root)
        seconds = {n: _time_run(n, frames, dt, repeats) for n in ("sort", "appearance", "rbpf")}
        out["pets_fps"] = {n: len(frames) / s for n, s in seconds.items()}
        out["pets_ms_per_frame"] = {n: 1000 * s / len(frames) for n, s in seconds.items()}
        out["rbpf_over_sort"] = seconds["rbpf"] / seconds["sort"]
    cost = {n: _rbpf_cost(n, repeats=repeats) for n in (10, 50, 100)}
    out["rbpf_ms_per_frame"] = {n: c[0] for n, c in cost.items()}
    out["sort_ms_per_frame_synthetic"] = {n: c[1] for n, c in cost.items()}
    out["rbpf_over_sort_by_targets"] = {n: c[0] / c[1] for n, c in cost.items()}
    out["rbpf_hypotheses"] = {n: c[2] for n, c in cost.items()}
    cpu = {n: _rbpf_cpu_cost(n) for n in (10, 50, 100)}
    out["rbpf_cpu_ms_per_frame"] = {n: c[0] for n, c in cpu.items()}
    out["sort_cpu_ms_per_frame_synthetic"] = {n: c[1] for n, c in cpu.items()}
    out["rbpf_over_sort_cpu_by_targets"] = {n: c[0] / c[1] for n, c in cpu.items()}
    sort = {n: _sort_cost(n) for n in (10, 50, 100)}
    out["ground_sort_ms_per_frame"] = {n: c[0] for n, c in sort.items()}
    out["image_sort_ms_per_frame"] = {n: c[1] for n, c in sort.items()}
    out["ground_over_image_sort"] = {n: c[0] / c[1] for n, c in sort.items()}
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(run(), indent=2))
