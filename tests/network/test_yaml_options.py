"""The new network and dissemination options work from a scenario (YAML keys, outputs)."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from simnet.runner import execute
from simnet.scenario import load_scenario

REPO = Path(__file__).resolve().parents[2]
QUICKSTART = REPO / "scenarios" / "quickstart.yaml"


def test_shared_channel_and_epidemic_fusion_from_yaml(tmp_path: Path) -> None:
    overrides = [
        "duration=4",
        "network.medium={kind: shared, rate_bps: 2.0e6}",
        "fusion.dissemination={kind: epidemic, ttl_s: 20, policy: drop_youngest}",
    ]
    result, _metrics, folder = execute(load_scenario(QUICKSTART, overrides), tmp_path / "run")
    msgs = pd.read_parquet(folder / "messages.parquet")
    assert {"via", "tx", "attempts"} <= set(msgs.columns)
    assert (msgs["attempts"] >= 1).all()
    assert "summary" in set(msgs["kind"])  # the contact-time summary vectors
    assert (msgs.loc[msgs["dst"].notna(), "dst"] != msgs.loc[msgs["dst"].notna(), "via"]).all()
    net = json.loads((folder / "metrics.json").read_text())["network"]
    d = net["dissemination"]
    assert d["bundles"] > 0 and 0 < d["delivery_ratio"] <= 1
    assert d["aoi_s"]["pairs"] == 6  # three nodes: every ordered pair holds galleries
    assert 0 < net["medium"]["utilisation_mean"] < 1
    assert set(net["delivery_ratio_by_kind"]) >= {"gallery", "summary"}
    assert result.scenario.fusion.dissemination.kind == "epidemic"
