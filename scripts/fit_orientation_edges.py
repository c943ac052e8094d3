"""Fit the shared k-means S2T bin edges (``trackers.orientation.KMEANS_EDGES``).

The paper's re-ID study bins a gallery by k-means over its S2T ratios. For trackers and
fusion, which need edges shared by every sensor before any gallery exists, the edges are
fitted once, the same way, on a reference sample: the BlazePose S2T ratios of every
ground-truth box of TUD-Campus and TUD-Stadtmitte (sequences no table evaluates), one
k-means per number of bins L = 2…8 (k-means++ seeded by 0), edges at the midpoints
between sorted centroids (:func:`trackers.gallery.kmeans_edges`).

    python scripts/fit_orientation_edges.py [--data DIR] [--cache DIR]

prints the table to paste into ``trackers/orientation.py``. Needs the vision extra (the
keypoints are computed once and cached, or read from an existing cache).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from simnet.datasets.root import default_data_root
from simnet.vision.pose import PoseEstimator
from simnet.vision.sequence_cache import sequence_keypoints
from trackers.gallery import kmeans_edges
from trackers.orientation import s2t_ratio

SEQUENCES = ("TUD-Campus", "TUD-Stadtmitte")


def reference_s2t(data: Path, cache: Path) -> np.ndarray:
    """S2T ratios of the reference sample (NaN where undefined)."""
    pose = PoseEstimator()
    kps = [sequence_keypoints(data / "mot15" / s, "gt", pose, cache) for s in SEQUENCES]
    return s2t_ratio(np.concatenate(kps))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=None, help="data root (with mot15/)")
    parser.add_argument("--cache", type=Path, default=Path.home() / ".cache" / "simnet")
    args = parser.parse_args()
    data = args.data if args.data is not None else default_data_root()
    s2t = reference_s2t(Path(data), args.cache)
    ok = np.isfinite(s2t)
    print(f"# {ok.sum()} defined S2T ratios of {len(s2t)} boxes ({', '.join(SEQUENCES)})")
    for n in range(2, 9):
        edges = kmeans_edges(s2t[ok], n, np.random.default_rng(0))
        print(f"    {n}: ({', '.join(f'{e:.4f}' for e in edges)}),")


if __name__ == "__main__":
    main()
