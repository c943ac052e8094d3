"""The shipped k-means S2T edges are what the fit on the reference sample gives."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from trackers.orientation import KMEANS_EDGES


@pytest.mark.slow
def test_kmeans_table_is_the_fit_on_the_tud_ground_truth(data_root: Path, cv2_mod) -> None:
    """BlazePose on every ground-truth box of TUD-Campus and TUD-Stadtmitte (cached after the
    first run), then one k-means per number of bins: the table to 4 decimals."""
    from simnet.vision.orientation_edges import fit_edges, reference_s2t
    from simnet.vision.sequence_cache import default_cache

    s2t = reference_s2t(data_root, default_cache())
    assert np.isfinite(s2t).sum() == 1134  # the sample the table documents
    fitted = fit_edges(s2t)
    for n, edges in KMEANS_EDGES.items():
        np.testing.assert_allclose(fitted[n], edges, atol=1e-4, err_msg=f"{n} bins")
