"""The re-ID study on real crops: the paper's Fig. 3 on PETS09-S2L1 (closing note of issue 10).

Ground-truth crops of a test sequence are embedded (by a network trained on *other*
sequences only: leave-one-sequence-out) and given S2T ratios from BlazePose keypoints; each
identity's features are split 80/20 into gallery and queries
(:func:`analysis.reid.reid_study`), and the gallery part is summarized as a ``full``,
``mean``, ``random``-2 and ``orientation``-L (L = 2…8, k-means edges over the gallery's S2T
values as in the paper) representation (:mod:`trackers.gallery`). An identity whose gallery
features all lack an S2T ratio keeps its mean as its only bin (the within-sensor fallback
of :func:`trackers.gallery.min_bin_distance`).

Run it with ``python -m simnet.vision.study [--work DIR] [--steps N]``; intermediate results
(keypoints, trained weights) are cached in the work folder.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from analysis.reid import reid_study
from simnet.datasets.root import default_data_root
from simnet.vision.cache import cache_key
from simnet.vision.embedders.base import Embedder
from simnet.vision.frames import open_frames
from simnet.vision.pose import PoseEstimator
from simnet.vision.training.bank import CropBank
from trackers.gallery import GallerySpec, empty_arrays, gallery_add, kmeans_edges
from trackers.orientation import s2t_ratio

Builder = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


def _ranks(inverse: np.ndarray) -> np.ndarray:
    """Position of each sample among the samples of its group."""
    order = np.argsort(inverse, kind="stable")
    starts = np.searchsorted(inverse[order], np.arange(inverse.max() + 1))
    rank = np.empty(len(inverse), np.int64)
    rank[order] = np.arange(len(inverse)) - starts[inverse[order]]
    return rank


def gallery_builder(
    kind: str, n_bins: int, rng: np.random.Generator, kmeans: bool = True
) -> Builder:
    """A builder (``analysis.reid`` protocol) of one gallery per identity.

    Parameters
    ----------
    kind : str
        ``full``, ``mean``, ``random`` or ``orientation``.
    n_bins : int
        ``L`` of ``random`` / ``orientation``.
    rng : numpy.random.Generator
        Random bins and the k-means initialization.
    kmeans : bool
        Orientation edges by k-means over the gallery's S2T values (else uniform in [-1, 1]).
    """

    def build(
        features: np.ndarray, s2t: np.ndarray, ids: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        labels, inverse = np.unique(ids, return_inverse=True)
        rank = _ranks(inverse)
        edges = None
        if kind == "orientation" and kmeans:
            edges = tuple(kmeans_edges(s2t, n_bins, rng))
        budget = int(rank.max()) + 1
        spec = GallerySpec(kind=kind, n_bins=n_bins, edges=edges, budget=budget)
        arrays = empty_arrays((len(labels),), spec, features.shape[1])
        slots = spec.assign(s2t, rng)
        if kind == "full":
            for r in range(budget):  # full galleries take one feature per track per call
                pick = rank == r
                gallery_add(arrays, (inverse[pick],), features[pick], slots[pick], spec)
        else:
            gallery_add(arrays, (inverse,), features, slots, spec)
        bins, counts, mean, n_mean = arrays
        empty = counts.sum(axis=1) == 0
        bins[empty, 0] = mean[empty]
        counts[empty, 0] = n_mean[empty]
        return labels, bins, counts

    return build


def study_builders(
    rng: np.random.Generator, bins: Sequence[int] = range(2, 9)
) -> dict[str, Builder]:
    """``full``, ``mean``, ``random-2`` and ``orientation-L`` builders (the paper's Fig. 3)."""
    out = {
        "full": gallery_builder("full", 1, rng),
        "mean": gallery_builder("mean", 1, rng),
        "random-2": gallery_builder("random", 2, rng),
    }
    for n in bins:
        out[f"orientation-{n}"] = gallery_builder("orientation", n, rng)
    return out


def bank_keypoints(bank: CropBank, seq_dirs: Sequence[Path], pose: PoseEstimator) -> np.ndarray:
    """BlazePose keypoints ``(n, 4, 3)`` of every crop of a bank (from the full frames)."""
    kps = np.zeros((len(bank), 4, 3))
    for s, seq in enumerate(seq_dirs):
        in_seq = bank.sequence == s
        frames = open_frames(seq)
        try:
            for k, image in frames.iter_frames(np.unique(bank.frame[in_seq])):
                m = np.flatnonzero(in_seq & (bank.frame == k))
                kps[m] = pose.keypoints(image, bank.boxes[m])
        finally:
            frames.close()
    return kps


def cached_keypoints(
    bank: CropBank, seq_dirs: Sequence[Path], pose: PoseEstimator, work: Path
) -> np.ndarray:
    """:func:`bank_keypoints`, cached in ``work`` under a key of the rows and pose settings."""
    key = cache_key(
        {
            "seqs": [p.name for p in seq_dirs],
            "rows": cache_key({"r": bank.row.tolist(), "s": bank.sequence.tolist()}),
            "pose": pose.config(),
        }
    )
    path = work / f"keypoints-{key[:16]}.npy"
    if path.is_file():
        return np.load(path)
    kps = bank_keypoints(bank, seq_dirs, pose)
    work.mkdir(parents=True, exist_ok=True)
    np.save(path, kps)
    return kps


def reid_table(
    features: np.ndarray, s2t: np.ndarray, ids: np.ndarray, seed: int = 0
) -> pd.DataFrame:
    """Rank-1, mAP and gallery size of every study representation on one seeded split.

    Parameters
    ----------
    features : ndarray, shape (n, D)
    s2t : ndarray, shape (n,)
        S2T ratios (NaN where undefined).
    ids : ndarray, shape (n,)
        Identity labels.
    seed : int
        Seeds the 80/20 split (``seed``) and the random bins / k-means (``seed + 1``).

    Returns
    -------
    pandas.DataFrame
        Columns of :data:`analysis.reid.REID_COLUMNS`; orientation rows only for ``L`` with
        at least ``2 L`` distinct S2T values (none without keypoints).
    """
    rng = np.random.default_rng(seed)
    distinct = len(np.unique(s2t[np.isfinite(s2t)]))
    bins = [n for n in range(2, 9) if distinct >= 2 * n]  # k-means needs the values
    builders = study_builders(np.random.default_rng(seed + 1), bins)
    return reid_study(features, s2t, ids, builders, rng)


def evaluate(
    embedder: Embedder, bank: CropBank, keypoints: np.ndarray, seed: int = 0
) -> pd.DataFrame:
    """:func:`reid_table` of one embedder on a bank, with an ``embedder`` column."""
    table = reid_table(embedder.embed(bank.crops), s2t_ratio(keypoints), bank.labels, seed)
    table.insert(0, "embedder", embedder.kind)
    return table


def _main(argv: Sequence[str] | None = None) -> int:  # pragma: no cover - a study, not a test
    from simnet.vision import deps
    from simnet.vision.embedders.cnn import CnnConfig
    from simnet.vision.embedders.color_hist import ColorHistEmbedder
    from simnet.vision.embedders.torch_embedder import TorchEmbedder
    from simnet.vision.embedders.weights import save_checkpoint
    from simnet.vision.training.bank import collect_crops
    from simnet.vision.training.loop import TrainConfig, train_embedder

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, default=Path("runs/reid-study"))
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args(argv)
    torch = deps.torch()
    torch.set_num_threads(args.threads)
    mot = default_data_root() / "mot15"
    train_seqs = [mot / "TUD-Campus", mot / "TUD-Stadtmitte"]
    test_seqs = [mot / "PETS09-S2L1"]
    net = CnnConfig()
    t0 = time.perf_counter()
    test_bank = collect_crops(test_seqs, net.input_size)
    kps = cached_keypoints(test_bank, test_seqs, PoseEstimator(), args.work)
    t_pose = time.perf_counter() - t0
    weights = args.work / f"tud-reid-s{args.seed}-{args.steps}.pt"
    if not weights.is_file():
        train_bank = collect_crops(train_seqs, net.input_size, min_height=30)

        def log(step: int, losses: np.ndarray) -> None:
            if step % 100 == 0 or step == args.steps - 1:
                print(f"step {step:5d}  loss {losses[0]:.3f}", file=sys.stderr, flush=True)

        result = train_embedder(
            train_bank, net, TrainConfig(steps=args.steps), np.random.default_rng(args.seed), log
        )
        meta = {"sequences": [p.name for p in train_seqs], "seconds": result.seconds}
        save_checkpoint(weights, result.module, result.config, meta)
    tables = [
        evaluate(TorchEmbedder.from_file(weights), test_bank, kps, args.seed),
        evaluate(ColorHistEmbedder(input_size=net.input_size), test_bank, kps, args.seed),
    ]
    table = pd.concat(tables, ignore_index=True)
    defined = float(np.isfinite(s2t_ratio(kps)).mean())
    print(table.to_string(index=False, float_format=lambda v: f"{v:.4f}"))
    print(f"crops {len(test_bank)}, identities {test_bank.n_classes}, S2T defined {defined:.3f}")
    summary = {
        "table": table.to_dict(orient="records"),
        "n_crops": len(test_bank),
        "s2t_defined": defined,
        "pose_seconds": t_pose,
    }
    (args.work / "reid_study.json").write_text(json.dumps(summary, indent=2), encoding="utf-8")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(_main())
