"""Shared k-means orientation bin edges, selectable in the trackers and in fusion."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from simnet.fusion.agent import representation, tracker_gallery_fits
from simnet.fusion.config import FusionConfig
from trackers import make_tracker
from trackers.gallery import GallerySpec
from trackers.orientation import KMEANS_EDGES, binning_edges


def test_kmeans_table_is_a_partition_for_every_number_of_bins() -> None:
    assert sorted(KMEANS_EDGES) == list(range(1, 9))
    lo, hi = KMEANS_EDGES[1]
    for n, edges in KMEANS_EDGES.items():
        e = np.array(edges)
        assert len(e) == n + 1 and np.all(np.diff(e) > 0)
        assert (e[0], e[-1]) == (lo, hi)  # the sample's range: outer bins are open-ended


def test_binning_edges() -> None:
    np.testing.assert_array_equal(binning_edges("uniform", 4), [-1.0, -0.5, 0.0, 0.5, 1.0])
    np.testing.assert_array_equal(binning_edges("kmeans", 3), KMEANS_EDGES[3])
    with pytest.raises(ValueError, match="1 to 8 bins"):
        binning_edges("kmeans", 9)
    with pytest.raises(ValueError, match="binning"):
        binning_edges("quantile", 3)


def test_tracker_bins_by_kmeans_edges() -> None:
    tracker = make_tracker("pos-ori", {"orientation_bins": "kmeans", "n_bins": 4})
    np.testing.assert_array_equal(tracker.gallery_spec().bin_edges(), KMEANS_EDGES[4])
    # a ratio of -0.45 is in the first k-means bin (< -0.3821), the second uniform one
    assert tracker.gallery_spec().assign(np.array([-0.45]), np.random.default_rng(0))[0] == 0
    uniform = make_tracker("pos-ori", {"n_bins": 4}).gallery_spec()
    assert uniform.assign(np.array([-0.45]), np.random.default_rng(0))[0] == 1
    explicit = make_tracker("pos-ori", {"orientation_bins": "kmeans", "edges": [-1, 0, 1]})
    assert explicit.gallery_spec().edges == (-1.0, 0.0, 1.0)  # explicit edges win


def test_fusion_bins_by_kmeans_edges_and_matches_a_kmeans_tracker() -> None:
    cfg = FusionConfig(policy="orientation", bins=6, bin_edges="kmeans")
    spec = representation(cfg)
    np.testing.assert_array_equal(spec.bin_edges(), KMEANS_EDGES[6])
    kmeans_tracker = make_tracker("pos-ori", {"orientation_bins": "kmeans"}).gallery_spec()
    uniform_tracker = make_tracker("pos-ori").gallery_spec()
    assert tracker_gallery_fits(kmeans_tracker, spec)
    assert not tracker_gallery_fits(uniform_tracker, spec)
    assert tracker_gallery_fits(uniform_tracker, representation(FusionConfig(bins=6)))
    assert representation(FusionConfig(bins=6)).bin_edges().tolist() == (
        GallerySpec("orientation", 6).bin_edges().tolist()
    )
    with pytest.raises(ValidationError, match="kmeans needs bins"):
        FusionConfig(bins=9, bin_edges="kmeans")
