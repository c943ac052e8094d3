"""Sharing policies on the three-camera walkway (non-overlapping views), calibrated looks.

What the studies find with the calibrated ``pets-cnn`` appearance (test seeds 1–5, the match
threshold 0.6 chosen on tuning seeds 101–102): with the end-of-run labels every sharing
policy gives clearly more multi-camera identity than no sharing (final IDF1 ≈ 0.36 without,
0.45–0.48 with), while the ordering among ``mean``, ``orientation`` and ``detections`` is
not stable (their intervals overlap; with RBPF per node orientation leads mean). As held
frame by frame (``multicam_online``) the policies are all within a few points of no sharing
on this non-overlapping walkway: matches are made late, after the people have left the
views. The tests assert only the first finding, as a statement over five seeds with 95 %
intervals, plus two properties that hold on any seed: orientation galleries cost a small
fraction of the `detections` policy's bytes, and the policy does not change single-camera
tracking.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from analysis.stats import mean_ci
from simnet.runner import execute
from simnet.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]
WALKWAY = REPO / "scenarios" / "walkway3.yaml"
POLICIES = ("none", "mean", "orientation", "detections")
TEST_SEEDS = (1, 2, 3, 4, 5)


def _run(tmp: Path, policy: str, seed: int | None = None) -> dict:
    sets = [f"fusion.policy={policy}"] + ([f"seed={seed}"] if seed is not None else [])
    _, metrics, _ = execute(load_scenario(WALKWAY, sets), tmp / f"{policy}-{seed}")
    return metrics


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict]:
    tmp = tmp_path_factory.mktemp("policies")
    return {policy: _run(tmp, policy) for policy in POLICIES}


def test_orientation_bytes_are_a_small_fraction_of_detections(results: dict[str, dict]) -> None:
    ori = results["orientation"]["network"]["bytes_on_air_total"]
    det = results["detections"]["network"]["bytes_on_air_total"]
    assert results["none"]["network"]["bytes_on_air_total"] == 0
    assert 0 < ori <= 0.05 * det


def test_single_camera_tracking_does_not_depend_on_the_policy(results: dict[str, dict]) -> None:
    per_cam = {p: {c: m["MOTA"] for c, m in results[p]["cameras"].items()} for p in POLICIES}
    assert all(v == per_cam["none"] for v in per_cam.values())


@pytest.mark.slow
def test_sharing_beats_no_sharing_over_five_seeds(tmp_path: Path) -> None:
    """Final multi-camera IDF1: each sharing policy's 95 % interval over the five test seeds
    lies above the interval of ``none``."""
    runs = {p: [_run(tmp_path, p, s) for s in TEST_SEEDS] for p in POLICIES}
    for key in ("multicam",):
        ci = {p: mean_ci(np.array([m[key]["IDF1"] for m in runs[p]]), unit=True) for p in POLICIES}
        for policy in ("mean", "orientation", "detections"):
            assert ci[policy][1] > ci["none"][2], (key, policy, ci)
