"""Network figures of a run: per-link bytes, connectivity over time, channel utilisation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from analysis.network_figures import (
    connectivity_over_time,
    link_bytes_matrix,
    plot_channel_utilisation,
    plot_connectivity,
    plot_link_bytes,
)

NODES = ["a", "b", "c"]


def _messages() -> pd.DataFrame:
    return pd.DataFrame(
        {
            "id": [1, 1, 1, 2, 3],
            "src": ["a", "a", "a", "b", "c"],
            "dst": ["b", "c", "a", "a", "b"],
            "bytes": [100, 100, 100, 50, 70],
            "via": ["a", "a", "b", "b", "c"],
            "tx": [0, 0, 1, 2, -1],  # message 3 never went on air
            "attempts": [1, 1, 1, 3, 1],
        }
    )


def test_link_bytes_counts_every_receiver_and_attempt() -> None:
    mat = link_bytes_matrix(_messages(), NODES)
    expected = np.array([[0, 100, 100], [100 + 150, 0, 0], [0, 0, 0]])
    np.testing.assert_array_equal(mat.to_numpy(), expected)
    assert list(mat.index) == NODES and list(mat.columns) == NODES


def test_link_bytes_without_via_uses_src() -> None:
    m = _messages().drop(columns=["via", "tx", "attempts"])
    mat = link_bytes_matrix(m, NODES)
    assert mat.loc["a", "a"] == 100 and mat.loc["b", "a"] == 50 and mat.loc["c", "b"] == 70


def test_connectivity_components_and_degree() -> None:
    # t = 0: a–b linked, c alone; t = 1: a line a–b–c
    rows = [
        (0.0, "a", 0.0), (0.0, "b", 5.0), (0.0, "c", 30.0),
        (1.0, "a", 0.0), (1.0, "b", 5.0), (1.0, "c", 12.0),
    ]  # fmt: skip
    plat = pd.DataFrame(rows, columns=["time", "sensor", "x"]).assign(y=0.0, z=10.0)
    c = connectivity_over_time(plat, range_m=8.0)
    assert list(c["components"]) == [2, 1]
    assert list(c["links"]) == [1, 2]
    assert list(c["largest"]) == [2, 3]
    assert c["degree_mean"].tolist() == [2 / 3, 4 / 3]
    assert list(c["degree_min"]) == [0, 1] and list(c["degree_max"]) == [1, 2]


def test_figures_are_written(tmp_path: Path) -> None:
    assert plot_link_bytes(_messages(), NODES, tmp_path / "links")[0].stat().st_size > 0
    plat = pd.DataFrame(
        {"time": [0.0, 0.0, 1.0, 1.0], "sensor": ["a", "b"] * 2, "x": [0, 1, 0, 50]}
    ).assign(y=0.0, z=0.0)
    assert plot_connectivity(plat, 10.0, tmp_path / "conn")[0].is_file()
    medium = {
        "utilisation": {"a": 0.5, "b": 0.25},
        "airtime_share": {"a": 0.2, "b": 0.1},
        "collision_rate": {"a": None, "b": 0.1},
    }
    assert plot_channel_utilisation(medium, tmp_path / "chan")[0].is_file()
    assert plot_channel_utilisation({}, tmp_path / "none") == []
    assert plot_link_bytes(_messages().iloc[:0], NODES, tmp_path / "empty") == []
