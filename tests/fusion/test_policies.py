"""Sharing policies on the three-camera walkway (non-overlapping views).

Expected ordering of multi-camera IDF1: none < mean < orientation ≲ detections, with
orientation galleries costing at most 5 % of the centralized detections' bytes. The
``≲`` has a stated tolerance: ``detections`` carries strictly more information, but its
association decisions fall at different times, so on one seed it can land a little
below ``orientation``; we allow 0.03 IDF1.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from simnet.runner import execute
from simnet.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]
WALKWAY = REPO / "scenarios" / "walkway3.yaml"
POLICIES = ("none", "mean", "orientation", "detections")
TOLERANCE = 0.03


@pytest.fixture(scope="module")
def results(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict]:
    out = {}
    for policy in POLICIES:
        loaded = load_scenario(WALKWAY, [f"fusion.policy={policy}"])
        _, metrics, _ = execute(loaded, tmp_path_factory.mktemp(policy) / "run")
        out[policy] = metrics
    return out


def _idf1(results: dict[str, dict], policy: str) -> float:
    return results[policy]["multicam"]["IDF1"]


def test_policy_ordering(results: dict[str, dict]) -> None:
    none, mean, ori, det = (_idf1(results, p) for p in POLICIES)
    assert none < mean < ori
    assert ori <= det + TOLERANCE


def test_orientation_bytes_are_a_small_fraction_of_detections(results: dict[str, dict]) -> None:
    ori = results["orientation"]["network"]["bytes_on_air_total"]
    det = results["detections"]["network"]["bytes_on_air_total"]
    assert results["none"]["network"]["bytes_on_air_total"] == 0
    assert 0 < ori <= 0.05 * det


def test_single_camera_tracking_does_not_depend_on_the_policy(results: dict[str, dict]) -> None:
    per_cam = {p: {c: m["MOTA"] for c, m in results[p]["cameras"].items()} for p in POLICIES}
    assert all(v == per_cam["none"] for v in per_cam.values())
