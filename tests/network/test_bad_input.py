"""Bad network input gives a clear error naming the key path, file and line."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from simnet.errors import InputError
from simnet.network.config import NetworkConfig, referenced_nodes
from tests.network.helpers import harness


@pytest.mark.parametrize(
    ("cfg", "loc"),
    [
        ({"link": {"latency": -0.1}}, ("link", "latency")),
        ({"link": {"rate_bps": 0}}, ("link", "rate_bps")),
        ({"link": {"loss": {"kind": "bernoulli", "p": 1.5}}}, ("link", "loss", "bernoulli", "p")),
        ({"link": {"loss": {"kind": "bernoulli", "p": -0.1}}}, ("link", "loss", "bernoulli", "p")),
        ({"topology": {"kind": "hypercube"}}, ("topology",)),
        (
            {"link": {"jitter": {"kind": "uniform", "max": -1}}},
            ("link", "jitter", "uniform", "max"),
        ),
        ({"windows": [{"kind": "periodic", "period": 1, "open": 2}]}, ("windows", 0, "periodic")),
        ({"failures": {"nodes": [{"node": "a", "at": 5, "until": 1}]}}, ("failures", "nodes", 0)),
        ({"link": {"lattency": 1}}, ("link", "lattency")),
        ({"link": {"loss": {"kind": "distance", "d50": 10}}}, ()),
    ],
)
def test_invalid_values_name_their_key(cfg: dict, loc: tuple) -> None:
    with pytest.raises(ValidationError) as err:
        NetworkConfig.model_validate(cfg)
    assert err.value.errors()[0]["loc"] == loc


def test_trace_with_malformed_line_names_file_and_line(tmp_path: Path) -> None:
    path = tmp_path / "contacts.txt"
    path.write_text("0 CONN a b up\n\n1.5 CONN a b sideways\n")
    with pytest.raises(InputError) as err:
        harness({"topology": {"kind": "trace", "path": str(path)}}, ["a", "b"])
    assert err.value.file == str(path) and err.value.line == 3
    assert "contacts.txt:3" in str(err.value) and "sideways" in str(err.value)


@pytest.mark.parametrize(
    ("text", "line"),
    [
        ("x CONN a b up\n", 1),
        ("0 CONN a b up\n1 CONN a z up\n", 2),
        ("1 DISC a b up\n", 1),
        ("1 CONN a b\n", 1),
    ],
)
def test_trace_errors(tmp_path: Path, text: str, line: int) -> None:
    path = tmp_path / "t.txt"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        harness({"topology": {"kind": "trace", "path": "t.txt"}}, ["a", "b"], base_dir=tmp_path)
    assert err.value.line == line


def test_missing_trace_file(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="file not found"):
        harness({"topology": {"kind": "trace", "path": "nope.txt"}}, ["a"], base_dir=tmp_path)


def test_edge_to_unknown_node() -> None:
    cfg = {"topology": {"kind": "edges", "edges": [["a", "b"], ["b", "zz"]]}}
    keys = referenced_nodes(NetworkConfig.model_validate(cfg))
    assert ("network.topology.edges[1][1]", "zz") in keys
    with pytest.raises(InputError) as err:
        harness(cfg, ["a", "b"])
    assert err.value.key == "network.topology.edges[1][1]"
    assert "'zz'" in str(err.value)


def test_referenced_nodes_cover_every_section() -> None:
    cfg = NetworkConfig.model_validate(
        {
            "topology": {"kind": "star", "center": "h"},
            "links": [{"src": "s", "dst": "t"}],
            "windows": [{"kind": "periodic", "period": 2, "open": 1, "links": [["w1", "w2"]]}],
            "failures": {
                "nodes": [{"node": "f", "at": 1}],
                "links": [{"a": "la", "b": "lb", "at": 1}],
                "partitions": [{"at": 1, "groups": [["p1"], ["p2", "p3"]]}],
                "random": [{"mtbf": 1, "mttr": 1, "nodes": ["r"]}],
            },
        }
    )
    got = dict((node, key) for key, node in referenced_nodes(cfg))
    assert got == {
        "h": "network.topology.center",
        "s": "network.links[0].src",
        "t": "network.links[0].dst",
        "w1": "network.windows[0].links[0][0]",
        "w2": "network.windows[0].links[0][1]",
        "f": "network.failures.nodes[0].node",
        "la": "network.failures.links[0].a",
        "lb": "network.failures.links[0].b",
        "p1": "network.failures.partitions[0].groups[0][0]",
        "p2": "network.failures.partitions[0].groups[1][0]",
        "p3": "network.failures.partitions[0].groups[1][1]",
        "r": "network.failures.random[0].nodes[0]",
    }


def test_edgelist_file_with_unknown_node(tmp_path: Path) -> None:
    (tmp_path / "g.txt").write_text("a b\n# comment\nb q\n")
    cfg = {"topology": {"kind": "file", "path": "g.txt"}}
    with pytest.raises(InputError) as err:
        harness(cfg, ["a", "b"], base_dir=tmp_path)
    assert err.value.line == 3 and "'q'" in str(err.value)
