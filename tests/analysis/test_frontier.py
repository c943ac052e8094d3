"""Pareto frontier, bytes-to-target interpolation and the summary over seeds (hand-made points)."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from analysis.frontier import (
    agreement_time_summary,
    bytes_to_fraction,
    bytes_to_fraction_by_seed,
    pareto_frontier,
    reach_table,
    summarise_reach,
)

# bytes/s, IDF1: points 1 (dominated by 0: more bytes, lower IDF1), 4 (dominated by 3:
# equal IDF1, more bytes) and 5 (NaN) are off the frontier.
B = np.array([100.0, 300.0, 1000.0, 10000.0, 20000.0, np.nan])
S = np.array([0.40, 0.35, 0.60, 0.80, 0.80, 0.99])


def test_frontier_keeps_only_non_dominated_points_by_bytes() -> None:
    assert pareto_frontier(B, S).tolist() == [0, 2, 3]


def test_frontier_of_unsorted_points_and_duplicates() -> None:
    b = np.array([50.0, 10.0, 10.0, 50.0, 5.0])
    s = np.array([0.9, 0.5, 0.7, 0.9, 0.7])
    # 4 dominates 1 and 2 (fewer bytes, >= IDF1); 0 and 3 are identical: the first is kept.
    assert pareto_frontier(b, s).tolist() == [4, 0]


def test_frontier_rejects_mismatched_shapes() -> None:
    with pytest.raises(ValueError, match="equal length"):
        pareto_frontier(np.zeros(3), np.zeros(2))


def test_interpolation_is_linear_in_log_bytes() -> None:
    # between (1000, 0.6) and (10000, 0.8): 0.7 is half-way → 10**3.5 bytes.
    assert bytes_to_fraction(B, S, 0.7) == pytest.approx(10**3.5, rel=1e-12)
    # a quarter of the way from 0.4 (100 B) to 0.6 (1000 B): 10**2.25
    assert bytes_to_fraction(B, S, 0.45) == pytest.approx(10**2.25, rel=1e-12)


def test_linear_scale_interpolates_on_bytes() -> None:
    assert bytes_to_fraction(B, S, 0.7, scale="linear") == pytest.approx(5500.0)


def test_target_exactly_at_a_frontier_point_gives_its_bytes() -> None:
    assert bytes_to_fraction(B, S, 0.6) == 1000.0
    assert bytes_to_fraction(B, S, 0.8) == 10000.0  # not the dominated 20000


def test_target_below_cheapest_point_is_reached_there() -> None:
    assert bytes_to_fraction(B, S, 0.1) == 100.0


def test_target_above_the_frontier_is_not_reached() -> None:
    assert math.isnan(bytes_to_fraction(B, S, 0.81))
    assert math.isnan(bytes_to_fraction(B, S, float("nan")))
    assert math.isnan(bytes_to_fraction(np.array([np.nan]), np.array([0.5]), 0.1))


def test_zero_byte_segment_falls_back_to_linear() -> None:
    b, s = np.array([0.0, 400.0]), np.array([0.3, 0.5])
    assert bytes_to_fraction(b, s, 0.4) == pytest.approx(200.0)
    assert bytes_to_fraction(b, s, 0.3) == 0.0


def _runs() -> pd.DataFrame:
    """Two seeds; central reaches 0.8 / 0.6; gallery's cloud per seed as below."""
    rows = [
        # policy, seed, bytes, idf1
        ("central", 1, 50000.0, 0.80),
        ("central", 2, 50000.0, 0.60),
        ("gallery", 1, 100.0, 0.50),
        ("gallery", 1, 1000.0, 0.70),
        ("gallery", 1, 10000.0, 0.78),  # target 0.76 lies between 1000 and 10000
        ("gallery", 2, 100.0, 0.57),  # target 0.57: exactly here
        ("gallery", 2, 1000.0, 0.55),
        ("none", 1, 0.0, 0.40),
        ("none", 2, 0.0, 0.58),  # 0.58 >= 0.57: reached at 0 bytes
    ]
    return pd.DataFrame(rows, columns=["fusion.policy", "seed", "bytes_per_node_s", "idf1"])


def test_per_seed_bytes_against_each_seeds_reference() -> None:
    per = bytes_to_fraction_by_seed(_runs(), score="idf1")
    got = {(p, s): b for p, s, b in zip(per["fusion.policy"], per.seed, per.bytes, strict=True)}
    w = (0.76 - 0.70) / (0.78 - 0.70)
    assert got[("gallery", 1)] == pytest.approx(10 ** (3 + w))
    assert got[("gallery", 2)] == 100.0
    assert math.isnan(got[("none", 1)])
    assert got[("none", 2)] == 0.0
    assert got[("central", 1)] == 50000.0
    assert per["target"].tolist()[:2] == pytest.approx([0.76, 0.57])


def test_summary_counts_seeds_reached() -> None:
    per = bytes_to_fraction_by_seed(_runs(), score="idf1")
    summary = summarise_reach(per, ["fusion.policy"]).set_index("fusion.policy")
    gallery, none = summary.loc["gallery"], summary.loc["none"]
    b1 = 10 ** (3 + (0.76 - 0.70) / (0.78 - 0.70))
    assert gallery.reached == "reached in 2/2 seeds"
    assert gallery["mean"] == pytest.approx(math.sqrt(b1 * 100.0))  # geometric: log bytes
    assert gallery["min"] == 100.0 and gallery["max"] == pytest.approx(b1)
    assert 0 < gallery["lo"] < gallery["mean"] < gallery["hi"]
    linear = summarise_reach(per, ["fusion.policy"], scale="linear").set_index("fusion.policy")
    assert linear.loc["gallery", "mean"] == pytest.approx((b1 + 100.0) / 2)
    assert linear.loc["gallery", "lo"] < 0  # the arithmetic interval of 2 seeds a decade apart
    assert gallery["median"] == pytest.approx((b1 + 100.0) / 2)
    # one of two seeds not reached: the mean is over the reached one, the median is +inf
    assert none.reached == "reached in 1/2 seeds"
    assert (none.n_seeds, none.n_reached) == (2, 1)
    assert none["mean"] == 0.0 and none["lo"] == 0.0 and none["hi"] == 0.0
    assert none["median"] == math.inf


def test_seed_without_reference_is_not_counted() -> None:
    runs = _runs()
    runs = runs[~((runs["fusion.policy"] == "central") & (runs.seed == 2))]
    per = bytes_to_fraction_by_seed(runs, score="idf1")
    summary = summarise_reach(per, ["fusion.policy"]).set_index("fusion.policy")
    assert summary.loc["gallery"].reached == "reached in 1/1 seeds"


def test_none_reached_gives_nan_summary() -> None:
    per = pd.DataFrame({"p": ["a", "a"], "target": [0.9, 0.9], "bytes": [np.nan, np.nan]})
    row = summarise_reach(per, ["p"]).iloc[0]
    assert row.reached == "reached in 0/2 seeds"
    assert math.isnan(row["mean"]) and math.isnan(row["min"])
    assert row["median"] == math.inf


def test_missing_column_is_named() -> None:
    with pytest.raises(KeyError, match="multicam_online_idf1"):
        bytes_to_fraction_by_seed(_runs())


def test_agreement_time_interval_is_not_bounded_to_unit() -> None:
    table = pd.DataFrame({"p": ["a"] * 3, "fusion_agreement_time_mean": [2.0, 4.0, 6.0]})
    row = agreement_time_summary(table, ["p"]).iloc[0]
    half = 4.302652729911275 * 2.0 / math.sqrt(3)  # t(0.975, 2) * sd / sqrt(n)
    assert row["mean"] == 4.0 and row["n"] == 3
    assert row["lo"] == pytest.approx(4.0 - half) and row["hi"] == pytest.approx(4.0 + half)


def test_reach_table_has_one_block_per_score() -> None:
    runs = _runs().assign(online=lambda d: d["idf1"] - 0.05)
    table = reach_table(runs, ("online", "idf1", "absent"))
    assert list(table.columns[:2]) == ["metric", "fusion.policy"]
    assert table["metric"].tolist() == ["online"] * 3 + ["idf1"] * 3
    final = table[table["metric"] == "idf1"].set_index("fusion.policy")
    assert final.loc["none"].reached == "reached in 1/2 seeds"
    # online: every IDF1 shifted by -0.05, the targets by -0.95 * 0.05 (a bit less), so
    # gallery seed 2 (0.52 against 0.5225) is no longer reached
    online = table[table["metric"] == "online"].set_index("fusion.policy")
    assert online.loc["gallery"].reached == "reached in 1/2 seeds"
    with pytest.raises(KeyError, match="none of the score columns"):
        reach_table(runs, ("absent",))
