"""Precomputed per-detection features from .npy and .parquet files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from simnet.datasets.features import load_features
from simnet.errors import InputError


def raw(n: int = 5, d: int = 4) -> np.ndarray:
    return np.random.default_rng(0).normal(size=(n, d))


def unit(x: np.ndarray) -> np.ndarray:
    return x / np.linalg.norm(x, axis=1, keepdims=True)


def test_npy(tmp_path: Path) -> None:
    path = tmp_path / "f.npy"
    np.save(path, raw())
    f = load_features(path, 5)
    assert f.dtype == np.float32
    np.testing.assert_allclose(f, unit(raw()), rtol=1e-6)
    with pytest.raises(InputError, match=r"expected shape \(6, D\)"):
        load_features(path, 6)


def test_parquet_columns_and_list_with_rows(tmp_path: Path) -> None:
    x = raw()
    wide = pd.DataFrame({f"f{k}": x[:, k] for k in range(4)})
    wide.to_parquet(tmp_path / "w.parquet")
    np.testing.assert_allclose(load_features(tmp_path / "w.parquet", 5), unit(x), rtol=1e-6)
    listed = pd.DataFrame({"row": [4, 0], "feature": [list(x[0]), list(x[1])]})
    listed.to_parquet(tmp_path / "l.parquet")
    f = load_features(tmp_path / "l.parquet", 5)
    np.testing.assert_allclose(f[4], unit(x[:1])[0], rtol=1e-6)
    np.testing.assert_allclose(f[0], unit(x[1:2])[0], rtol=1e-6)
    assert np.isnan(f[1:4]).all()


def test_errors(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="not found"):
        load_features(tmp_path / "none.npy", 3)
    (tmp_path / "f.txt").write_text("1 2 3")
    with pytest.raises(InputError, match="unknown feature file type"):
        load_features(tmp_path / "f.txt", 1)
    pd.DataFrame({"row": [0, 0], "f0": [1.0, 2.0]}).to_parquet(tmp_path / "d.parquet")
    with pytest.raises(InputError, match="duplicate"):
        load_features(tmp_path / "d.parquet", 2)
    pd.DataFrame({"f0": [1.0], "f2": [2.0]}).to_parquet(tmp_path / "g.parquet")
    with pytest.raises(InputError, match="without gaps"):
        load_features(tmp_path / "g.parquet", 1)
    bad = raw()
    bad[2, 1] = np.inf
    np.save(tmp_path / "inf.npy", bad)
    with pytest.raises(InputError, match="row 2"):
        load_features(tmp_path / "inf.npy", 5)
