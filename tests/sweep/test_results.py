"""Flattening, the store, aggregation over seeds, export and plots, on hand-built results."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from simnet.errors import InputError
from simnet.sweep.aggregate import aggregate
from simnet.sweep.export import export_results, load_results, results_table
from simnet.sweep.plot import curves, plot_figure, plot_xy
from simnet.sweep.store import ResultStore
from simnet.sweep.summary import bytes_on_air_per_node_s, flatten_metrics


def test_flatten_metrics_names_and_values() -> None:
    metrics = {
        "cameras": {
            "b": {"MOTA": 0.5, "IDF1": 0.25, "IDSW": 3, "HOTA curve": [1, 2]},
            "a": {"MOTA": 0.7, "IDF1": 0.75, "IDSW": 1},
        },
        "multicam": {"IDF1": 0.6, "IDP": None, "Cameras": 2},
        "network": {
            "bytes_on_air_per_node_per_s_mean": 1234.5,
            "latency_s": {"p95": 0.02},
            "links": {"a->b": {"bytes": 10}},
            "ok": True,
        },
    }
    flat = flatten_metrics(metrics)
    assert list(flat) == sorted(flat)
    expected = {
        "bytes_per_node_s": 1234.5,
        "mean_idf1": 0.5,
        "mean_idsw": 2.0,
        "mean_mota": 0.6,
        "multicam_cameras": 2.0,
        "multicam_idf1": 0.6,
        "network_bytes_on_air_per_node_per_s_mean": 1234.5,
        "network_latency_s_p95": 0.02,
        "sum_idsw": 4.0,
    }
    for name, value in expected.items():
        assert flat[name] == value, name
    assert math.isnan(flat["multicam_idp"]) and math.isnan(flat["multicam_idr"])
    assert not any("links" in k or "curve" in k or k.endswith("_ok") for k in flat)
    empty = flatten_metrics({})
    assert set(empty) == {
        "bytes_per_node_s", "mean_idf1", "mean_mota", "multicam_idf1", "multicam_idp",
        "multicam_idr",
    }  # fmt: skip
    assert all(math.isnan(v) for v in empty.values())


def test_bytes_on_air_counts_each_broadcast_once() -> None:
    messages = pd.DataFrame(
        {
            "id": [1, 1, 2, 3],
            "src": ["a", "a", "b", "a"],
            "dst": ["b", "c", "a", "b"],
            "kind": ["gallery"] * 4,
            "bytes": [100, 100, 40, 60],
            "hops": [1, 1, 1, 1],
            "sent_at": [0.5, 0.5, 1.0, 1.5],
            "delivered_at": [0.6, np.nan, 1.1, 1.6],
            "dropped_reason": ["", "loss", "", ""],
        }
    )
    # transmissions: id 1 once (100 B), id 2 (40 B), id 3 (60 B) = 200 B over 2 nodes x 4 s
    assert bytes_on_air_per_node_s(messages, ["a", "b"], 4.0) == 200 / 8
    assert bytes_on_air_per_node_s(messages.iloc[:0], ["a", "b"], 4.0) == 0.0


def _row(key: str, policy: str, p: float, seed: int, idf1: float, bw: float, status: str = "ok"):
    return {
        "key": key, "idx": 0, "variant": None, "params": {"fusion.policy": policy, "loss.p": p},
        "seed": seed, "status": status, "error": "" if status == "ok" else "boom",
        "attempts": 1, "metrics": {"multicam_idf1": idf1, "bytes_per_node_s": bw} if status == "ok"
        else {}, "wall_time_s": 0.1, "worker": "h:1", "session": 1, "run_dir": f"runs/{key}",
    }  # fmt: skip


@pytest.fixture()
def sweep_dir(tmp_path: Path) -> Path:
    """A results store with 2 policies x 2 loss values x 3 seeds, and one failed run."""
    with ResultStore(tmp_path / "results.sqlite") as store:
        store.set_meta({"axes": ["fusion.policy", "loss.p"], "variants": []})
        n = 0
        for policy, bw in (("mean", 1000.0), ("orientation", 4000.0)):
            for p in (0.0, 0.5):
                for seed in range(3):
                    idf1 = 0.9 - 0.4 * p + (0.05 if policy == "orientation" else 0) + 0.01 * seed
                    store.record(_row(f"k{n:02d}", policy, p, seed, idf1, bw * (1 + p) + seed))
                    n += 1
        store.record(_row("zz", "mean", 0.0, 9, 0.0, 0.0, status="failed"))
    return tmp_path


def test_store_round_trips_floats_exactly(tmp_path: Path) -> None:
    value = 0.1 + 0.2
    with ResultStore(tmp_path / "s.sqlite") as store:
        store.record(_row("a", "mean", 1e-300, 0, value, math.nan))
        rows = list(store.rows())
    assert rows[0]["metrics"]["multicam_idf1"] == value
    assert math.isnan(rows[0]["metrics"]["bytes_per_node_s"])
    assert rows[0]["params"]["loss.p"] == 1e-300
    with pytest.raises(InputError, match=r"nothing: not a sweep folder \(no results\.sqlite\)"):
        ResultStore(tmp_path / "nothing" / "results.sqlite", readonly=True)


def test_results_table_columns_and_order(sweep_dir: Path) -> None:
    table, settings = load_results(sweep_dir)
    assert settings == ["fusion.policy", "loss.p"]
    assert list(table.columns) == [
        "key", "fusion.policy", "loss.p", "seed", "status", "error", "attempts", "run_dir",
        "bytes_per_node_s", "multicam_idf1",
    ]  # fmt: skip
    assert list(table["key"]) == sorted(table["key"])
    assert table["loss.p"].dtype == np.float64 and table["seed"].dtype == np.int64
    assert table.loc[table["key"] == "zz", "status"].item() == "failed"


def test_aggregate_mean_and_t_interval_over_seeds(sweep_dir: Path) -> None:
    table, settings = load_results(sweep_dir)
    agg = aggregate(table, settings, ["multicam_idf1"])
    assert list(agg.columns) == [
        "fusion.policy", "loss.p", "n", "multicam_idf1_mean", "multicam_idf1_lo",
        "multicam_idf1_hi",
    ]  # fmt: skip
    assert len(agg) == 4 and list(agg["n"]) == [3, 3, 3, 3]  # the failed run is left out
    row = agg.iloc[1]  # mean, p = 0.5: values 0.7, 0.71, 0.72
    values = np.array([0.7, 0.71, 0.72])
    z = np.log(values / (1 - values))  # IDF1 is in [0, 1]: the interval is on the logit scale
    half = stats.t.ppf(0.975, 2) * z.std(ddof=1) / math.sqrt(3)
    assert (row["fusion.policy"], row["loss.p"]) == ("mean", 0.5)
    assert row["multicam_idf1_mean"] == pytest.approx(0.71, abs=1e-12)
    assert row["multicam_idf1_lo"] == pytest.approx(1 / (1 + np.exp(half - z.mean())), abs=1e-12)
    assert row["multicam_idf1_hi"] == pytest.approx(1 / (1 + np.exp(-half - z.mean())), abs=1e-12)
    one = aggregate(table[table["seed"] == 0], settings, ["multicam_idf1"])
    assert (one["multicam_idf1_lo"] == one["multicam_idf1_mean"]).all()


def test_export_writes_the_tables(sweep_dir: Path) -> None:
    paths = export_results(sweep_dir)
    assert [p.name for p in paths] == [
        "results.parquet",
        "results.csv",
        "summary.csv",
        "timings.csv",
    ]
    with ResultStore(sweep_dir / "results.sqlite", readonly=True) as store:
        expected = results_table(store)
    pd.testing.assert_frame_equal(pd.read_parquet(paths[0]), expected)
    back = pd.read_csv(paths[1], keep_default_na=False, na_values=[""])
    assert back["multicam_idf1"].iloc[:12].tolist() == expected["multicam_idf1"].iloc[:12].tolist()
    assert len(pd.read_csv(paths[2])) == 4


def test_curves_split_by_hue_and_label_points(sweep_dir: Path) -> None:
    table, settings = load_results(sweep_dir)
    ok = table[table["status"] == "ok"]
    by_loss = curves(ok, settings, "loss.p", "multicam_idf1", "fusion.policy")
    assert [c.label for c in by_loss] == ["mean", "orientation"]
    assert by_loss[0].x.tolist() == [0.0, 0.5]
    assert by_loss[0].y == pytest.approx([0.91, 0.71])
    by_bw = curves(ok, settings, "bytes_per_node_s", "multicam_idf1", "fusion.policy")
    assert by_bw[0].point_labels == ["p=0", "p=0.5"]
    assert by_bw[0].x == pytest.approx([1001.0, 1501.0])  # mean over seeds 0, 1, 2


def test_plots_write_non_empty_images(sweep_dir: Path) -> None:
    paths = plot_xy(sweep_dir, "bytes_per_node_s", "multicam_idf1", "fusion.policy")
    assert [p.suffix for p in paths] == [".png", ".pdf"]
    assert all(p.stat().st_size > 5000 for p in paths)
    for figure in ("accuracy-vs-bandwidth", "dropout-topology"):
        hue = "fusion.policy" if figure == "dropout-topology" else None
        out = plot_figure(sweep_dir, figure, hue=hue, out=sweep_dir / "fig" / figure)
        assert out[0].stat().st_size > 5000
    with pytest.raises(InputError, match="did you mean 'multicam_idf1'"):
        plot_xy(sweep_dir, "loss.p", "multicam_idf")
    with pytest.raises(InputError, match="containing 'latency'"):
        plot_figure(sweep_dir, "latency")
    with pytest.raises(InputError, match="no finished runs"):
        plot_xy(sweep_dir, "loss.p", where=["fusion.policy=none"])


def test_named_figures_on_a_one_axis_sweep(tmp_path: Path) -> None:
    """latency works on a latency-only sweep; dropout-topology says what it needs."""
    with ResultStore(tmp_path / "results.sqlite") as store:
        store.set_meta({"axes": ["network.link.latency"], "variants": []})
        for n, (lat, seed) in enumerate((a, s) for a in (0.01, 0.1, 1.0) for s in range(2)):
            row = _row(f"k{n:02d}", "mean", 0.0, seed, 0.9 - 0.1 * lat, 1000.0)
            row["params"] = {"network.link.latency": lat}
            store.record(row)
    out = plot_figure(tmp_path, "latency", out=tmp_path / "fig" / "latency")
    assert out[0].suffix == ".png" and out[0].stat().st_size > 5000
    with pytest.raises(InputError) as err:
        plot_figure(tmp_path, "dropout-topology")
    assert str(err.value).startswith("--figure dropout-topology needs a swept key containing")
    assert "this sweep varies: network.link.latency" in str(err.value)
