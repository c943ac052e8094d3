"""Benchmark: all metric families (CLEAR, identity, HOTA) on PETS09-S2L1 against TrackEval 1.3.0.

The tracker output is the ground truth, perturbed deterministically (seeded): boxes jittered,
8 % of rows dropped, identity swaps and fragmentations, and short false-positive tracks, for
about as many rows as the ground truth. Both implementations score the same files; the script
reports the wall times (best of several repeats), their ratio and the largest difference
between the metric values.

TrackEval runs in its own environment (``pip install --no-deps trackeval==1.3.0`` plus numpy
and scipy), found through ``$SIMNET_TRACKEVAL_PYTHON`` or ``<repo>/../venv-trackeval``. This
same file is executed there with ``--trackeval-worker`` and then imports nothing from the
project.

Run: ``PYTHONPATH=. python benchmarks/bench_metrics.py`` (prints JSON).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
SEQUENCE = "PETS09-S2L1"
REPEATS = 5
SEED = 20240611

# TrackEval field -> our key
FIELD_MAP = {
    "MOTA": ("CLEAR", "MOTA"),
    "MOTP": ("CLEAR", "MOTP"),
    "FP": ("CLEAR", "CLR_FP"),
    "FN": ("CLEAR", "CLR_FN"),
    "IDSW": ("CLEAR", "IDSW"),
    "Frag": ("CLEAR", "Frag"),
    "MT": ("CLEAR", "MT"),
    "PT": ("CLEAR", "PT"),
    "ML": ("CLEAR", "ML"),
    "Recall": ("CLEAR", "CLR_Re"),
    "Precision": ("CLEAR", "CLR_Pr"),
    "IDF1": ("Identity", "IDF1"),
    "IDP": ("Identity", "IDP"),
    "IDR": ("Identity", "IDR"),
    "IDTP": ("Identity", "IDTP"),
    "IDFP": ("Identity", "IDFP"),
    "IDFN": ("Identity", "IDFN"),
    "HOTA": ("HOTA", "HOTA"),
    "DetA": ("HOTA", "DetA"),
    "AssA": ("HOTA", "AssA"),
    "LocA": ("HOTA", "LocA"),
}


def data_root() -> Path:
    """``$SIMNET_DATA`` or ``<repo>/../shared/data``."""
    return Path(os.environ.get("SIMNET_DATA", REPO.parent / "shared" / "data"))


def trackeval_python() -> Path:
    """Interpreter of the TrackEval environment."""
    default = REPO.parent / "venv-trackeval" / "bin" / "python"
    return Path(os.environ.get("SIMNET_TRACKEVAL_PYTHON", default))


def perturbed_tracker(gt: np.ndarray, n_frames: int, rng: np.random.Generator) -> np.ndarray:
    """A tracker output of about the ground truth's size with typical errors.

    Parameters
    ----------
    gt : ndarray, shape (n, 10)
        Ground-truth rows.
    n_frames : int
        Sequence length (frames 1..n_frames).
    rng : numpy.random.Generator

    Returns
    -------
    ndarray, shape (m, 10)
        Rows sorted by frame, ids unique per frame.
    """
    rows = gt[gt[:, 6].astype(int) != 0].copy()
    rows = rows[rng.random(len(rows)) > 0.08]
    w, h = rows[:, 4].copy(), rows[:, 5].copy()
    rows[:, 2] += rng.normal(0, 0.06, len(rows)) * w
    rows[:, 3] += rng.normal(0, 0.06, len(rows)) * h
    rows[:, 4] = w * np.exp(rng.normal(0, 0.06, len(rows)))
    rows[:, 5] = h * np.exp(rng.normal(0, 0.06, len(rows)))
    ids = np.unique(rows[:, 1])
    new_ids = rows[:, 1].copy()
    n_swaps = min(6, len(ids) // 2)
    for a, b in rng.choice(ids, size=(n_swaps, 2), replace=False):
        after = rows[:, 0] > rng.integers(1, n_frames)
        new_ids[after & (rows[:, 1] == a)] = b
        new_ids[after & (rows[:, 1] == b)] = a
    for k, ident in enumerate(rng.choice(ids, size=min(6, len(ids)), replace=False)):
        after = (rows[:, 0] > rng.integers(1, n_frames)) & (rows[:, 1] == ident)
        new_ids[after] = 1000 + k
    rows[:, 1] = new_ids
    fps = []
    for k in range(len(rows) // 100):
        start = int(rng.integers(1, n_frames - 10))
        x0, y0 = rng.uniform(0, 700), rng.uniform(0, 450)
        vx, vy = rng.normal(0, 2, 2)
        for j in range(10):
            fps.append([start + j, 5000 + k, x0 + j * vx, y0 + j * vy, 35, 90, 1, -1, -1, -1])
    out = np.vstack([rows, np.asarray(fps)])
    out[:, 6] = 1.0
    out[:, 7:] = -1.0
    return out[np.argsort(out[:, 0], kind="stable")]


def _write_layout(root: Path, gt: np.ndarray, res: np.ndarray, n_frames: int) -> tuple[Path, Path]:
    """TrackEval folders: ``gt/<seq>/gt/gt.txt`` and ``trackers/bench/data/<seq>.txt``."""
    from analysis.motio import write_mot_file

    gt_file = root / "gt" / SEQUENCE / "gt" / "gt.txt"
    res_file = root / "trackers" / "bench" / "data" / f"{SEQUENCE}.txt"
    write_mot_file(gt_file, gt)
    write_mot_file(res_file, res)
    ini = f"[Sequence]\nname={SEQUENCE}\nseqLength={n_frames}\n"
    (root / "gt" / SEQUENCE / "seqinfo.ini").write_text(ini)
    return gt_file, res_file


def _trackeval_worker(root: str, n_frames: int, repeats: int) -> dict:
    """Runs inside the TrackEval environment: time and score with TrackEval 1.3.0."""
    import trackeval  # only installed in the benchmark environment

    config = {
        "GT_FOLDER": f"{root}/gt",
        "TRACKERS_FOLDER": f"{root}/trackers",
        "BENCHMARK": "MOT15",
        "SKIP_SPLIT_FOL": True,
        "SEQ_INFO": {SEQUENCE: n_frames},
        "TRACKERS_TO_EVAL": ["bench"],
        "PRINT_CONFIG": False,
    }
    metrics = [
        trackeval.metrics.HOTA({"PRINT_CONFIG": False}),
        trackeval.metrics.CLEAR({"PRINT_CONFIG": False}),
        trackeval.metrics.Identity({"PRINT_CONFIG": False}),
    ]
    best_total = best_score = float("inf")
    values: dict = {}
    for _ in range(repeats):
        t0 = time.perf_counter()
        dataset = trackeval.datasets.MotChallenge2DBox(config)
        raw = dataset.get_raw_seq_data("bench", SEQUENCE)
        t1 = time.perf_counter()
        data = dataset.get_preprocessed_seq_data(raw, "pedestrian")
        values = {m.get_name(): m.eval_sequence(data) for m in metrics}
        t2 = time.perf_counter()
        best_total = min(best_total, t2 - t0)
        best_score = min(best_score, t2 - t1)
    flat = {}
    for key, (family, field) in FIELD_MAP.items():
        value = values[family][field]
        flat[key] = float(np.mean(value))
    return {"total_s": best_total, "scoring_s": best_score, "values": flat}


def _ours(gt_file: Path, res_file: Path, repeats: int) -> dict:
    """Time and score with :mod:`analysis`."""
    from analysis.evaluate import evaluate_sequence
    from analysis.motio import read_mot_file

    best_total = best_score = float("inf")
    values: dict = {}
    for _ in range(repeats):
        t0 = time.perf_counter()
        gt, res = read_mot_file(gt_file), read_mot_file(res_file)
        t1 = time.perf_counter()
        values = evaluate_sequence(gt, res)
        t2 = time.perf_counter()
        best_total = min(best_total, t2 - t0)
        best_score = min(best_score, t2 - t1)
    return {"total_s": best_total, "scoring_s": best_score, "values": values}


def _compare(ours: dict, theirs: dict) -> tuple[float, list[str]]:
    """Largest absolute difference over all values, and the keys that differ beyond 1e-9."""
    diffs = {k: abs(float(ours[k]) - theirs[k]) for k in FIELD_MAP}
    return max(diffs.values()), sorted(k for k, d in diffs.items() if d > 1e-9)


def run() -> dict:
    """Run the benchmark; returns times (s), speed-up ratios and the value check."""
    from analysis.motio import read_mot_file, read_seqinfo

    seq_dir = data_root() / "mot15" / SEQUENCE
    gt = read_mot_file(seq_dir / "gt" / "gt.txt")
    n_frames = int(read_seqinfo(seq_dir / "seqinfo.ini")["seqLength"])
    res = perturbed_tracker(gt, n_frames, np.random.default_rng(SEED))
    with tempfile.TemporaryDirectory() as tmp:
        gt_file, res_file = _write_layout(Path(tmp), gt, res, n_frames)
        ours = _ours(gt_file, res_file, REPEATS)
        if not trackeval_python().is_file():
            return {
                "sequence": SEQUENCE,
                "ours_total_s": ours["total_s"],
                "trackeval": f"not installed ({trackeval_python()}); see the module docstring",
            }
        cmd = [str(trackeval_python()), __file__, "--trackeval-worker", tmp, str(n_frames)]
        done = subprocess.run(cmd, capture_output=True, text=True, check=True)
        theirs = json.loads(done.stdout.strip().splitlines()[-1])
    max_diff, differing = _compare(ours["values"], theirs["values"])
    return {
        "sequence": SEQUENCE,
        "gt_rows": len(gt),
        "tracker_rows": len(res),
        "ours_total_s": ours["total_s"],
        "trackeval_total_s": theirs["total_s"],
        "speedup_total": theirs["total_s"] / ours["total_s"],
        "ours_scoring_s": ours["scoring_s"],
        "trackeval_scoring_s": theirs["scoring_s"],
        "speedup_scoring": theirs["scoring_s"] / ours["scoring_s"],
        "max_abs_diff": max_diff,
        "differing_keys": differing,
        "identical": not differing,
        "values": {k: ours["values"][k] for k in FIELD_MAP},
    }


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--trackeval-worker":
        result = _trackeval_worker(sys.argv[2], int(sys.argv[3]), REPEATS)
        print(json.dumps(result))
    else:
        print(json.dumps(run(), indent=2))
