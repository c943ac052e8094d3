"""``fusion.batch_jitter``: when in each period a node runs its fusion batch."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.fusion.agent import FusionAgent
from simnet.fusion.config import FusionConfig
from tests.network.helpers import harness

T = 10


def _agent(jitter: str, seed: int = 0, network: object | None = None) -> FusionAgent:
    cfg = FusionConfig(period_frames=T, batch_jitter=jitter)  # type: ignore[arg-type]
    net = network if network is not None else object()
    return FusionAgent(0, "n0", cfg, net, np.random.default_rng(seed))  # type: ignore[arg-type]


def _batches(agent: FusionAgent, n_frames: int, skip: range = range(0)) -> np.ndarray:
    return np.array([f for f in range(1, n_frames + 1) if f not in skip and agent.batch_due(f)])


def test_none_is_every_multiple_of_the_period() -> None:
    assert _batches(_agent("none"), 95).tolist() == list(range(10, 91, 10))


def test_phase_is_one_fixed_offset_per_node_from_its_fusion_stream() -> None:
    for seed in (1, 2, 3):
        offset = int(np.random.default_rng(seed).integers(0, T))  # the stream's first draw
        frames = _batches(_agent("phase", seed), 200)
        expected = [w * T + offset for w in range(20) if w * T + offset >= 1]
        assert frames.tolist() == expected


def test_random_draws_a_new_uniform_offset_every_period() -> None:
    frames = _batches(_agent("random", 7), 20_000)
    windows, offsets = np.divmod(frames, T)
    # one batch in every period (period 0 only if its offset is not frame 0)
    assert np.array_equal(windows, np.arange(windows[0], 2000))
    counts = np.bincount(offsets, minlength=T)
    # 2000 draws, 200 expected per offset, binomial std 13.4: within 5 std
    assert np.abs(counts - 200).max() < 5 * np.sqrt(2000 * 0.1 * 0.9)


def test_a_missed_batch_frame_skips_that_period_only() -> None:
    agent = _agent("phase", 1)
    offset = int(np.random.default_rng(1).integers(0, T))
    down = range(30, 40)  # the node is down for one whole period
    frames = _batches(agent, 80, skip=down).tolist()
    assert 30 + offset not in frames
    assert frames == [w * T + offset for w in range(8) if w != 3 and w * T + offset >= 1]


def test_auto_is_random_on_a_shared_channel_and_none_otherwise() -> None:
    assert _agent("auto").jitter == "none"
    cfg = {"topology": {"kind": "full"}, "medium": {"kind": "shared", "rate_bps": 1e6}}
    shared = harness(cfg, ["n0", "n1"]).net
    assert _agent("auto", network=shared).jitter == "random"


@pytest.mark.parametrize("rate", [2e6])
def test_jittered_batches_collide_less_on_a_shared_channel(rate: float) -> None:
    """Ten nodes in one collision domain broadcast a 6 kB gallery (five 1400-byte fragments)
    per 1 s batch (10 fps, T = 10): in step, the fragments of ten senders contend at once and
    many collide (broadcasts are not retried); with random offsets most get through."""
    nodes = [f"n{i}" for i in range(10)]
    cfg = {
        "topology": {"kind": "full"},
        "link": {"latency": 0.001},
        "interface": {"mtu_bytes": 1400, "header_bytes": 28, "fragment_header_bytes": 8},
        "medium": {"kind": "shared", "rate_bps": rate},
    }
    ratio = {}
    for jitter in ("none", "random"):
        h = harness(cfg, nodes, seed=3)
        agents = [_agent(jitter, seed=i, network=h.net) for i in range(len(nodes))]
        for frame in range(1, 301):
            h.env.run(until=frame * 0.1)
            for node, agent in zip(nodes, agents, strict=True):
                if agent.batch_due(frame):
                    h.net.send(node, bytes(6000), "gallery")
        h.env.run(until=32.0)
        table = h.frame()
        ratio[jitter] = float(np.isfinite(table["delivered_at"]).mean())
    # measured (seed 3): 0.56 in step, 0.95 jittered
    assert ratio["none"] < 0.7 and ratio["random"] > 0.9
