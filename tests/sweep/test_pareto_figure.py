"""The ``pareto`` named figure on a hand-made results store."""

from __future__ import annotations

import struct
from pathlib import Path

import pytest

from simnet.errors import InputError
from simnet.sweep.plot import plot_figure
from simnet.sweep.store import ResultStore

# policy → (bytes per bins value, final IDF1 per bins value); online IDF1 = final - 0.1
POLICIES = {
    "central": ([20000.0, 20000.0], [0.80, 0.80]),
    "orientation": ([400.0, 1600.0], [0.70, 0.78]),
    "mean": ([200.0, 250.0], [0.65, 0.60]),  # the second setting is dominated
    "none": ([0.0, 0.0], [0.50, 0.50]),
}


def _store(folder: Path, axes: list[str], with_policy: bool = True) -> Path:
    with ResultStore(folder / "results.sqlite") as store:
        store.set_meta({"axes": axes, "variants": []})
        n = 0
        for policy, (bws, idf1s) in POLICIES.items():
            for bins, bw, idf1 in zip((1, 4), bws, idf1s, strict=True):
                for seed in range(5):
                    wobble = 0.01 * (seed - 2)
                    metrics = {"multicam_idf1": idf1 + wobble,
                               "multicam_online_idf1": idf1 - 0.1 + wobble,
                               "bytes_per_node_s": bw * (1 + 0.02 * seed)}  # fmt: skip
                    params = {"fusion.bins": bins}
                    if with_policy:
                        params["fusion.policy"] = policy
                    store.record({
                        "key": f"k{n:03d}", "idx": n, "variant": None, "params": params,
                        "seed": seed, "status": "ok", "error": "", "attempts": 1,
                        "metrics": metrics, "wall_time_s": 0.1, "worker": "h:1", "session": 1,
                        "run_dir": f"runs/k{n:03d}",
                    })  # fmt: skip
                    n += 1
                if not with_policy:
                    break
            if not with_policy:
                break
    return folder


def _png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


def test_pareto_draws_online_and_final_panels(tmp_path: Path) -> None:
    sweep = _store(tmp_path, ["fusion.policy", "fusion.bins"])
    png, pdf = plot_figure(sweep, "pareto", out=tmp_path / "fig" / "pareto")
    assert png.suffix == ".png" and pdf.is_file()
    width, height = _png_size(png)
    assert (width, height) == (2 * 780, 630)  # two 5.2 in panels x 4.2 in at 150 dpi
    one, _ = plot_figure(sweep, "pareto", y="multicam_idf1", out=tmp_path / "fig" / "final")
    assert _png_size(one) == (780, 630)


def test_pareto_needs_a_policy_axis(tmp_path: Path) -> None:
    sweep = _store(tmp_path, ["fusion.bins"], with_policy=False)
    with pytest.raises(InputError, match="pareto needs a swept key containing 'policy'") as info:
        plot_figure(sweep, "pareto")
    assert "this sweep varies: fusion.bins" in info.value.one_line()
