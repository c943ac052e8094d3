"""Position-gated cross-camera association and the ground block of the wire format."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.fusion.agent import FusionAgent
from simnet.fusion.config import FusionConfig
from simnet.fusion.messages import (
    GALLERY_HEADER_BYTES,
    GROUND_RECORD_BYTES,
    GalleryMessage,
    compact_track_bytes,
    decode_message,
    gallery_track_bytes,
)
from simnet.fusion.positions import PositionParams, pack_states, position_cost
from simnet.network.base import Delivery
from trackers.types import Detections, TrackFrame


def _rows(xy: list[list[float]], var: float = 0.04) -> np.ndarray:
    x = np.zeros((len(xy), 4))
    x[:, :2] = xy
    P = np.broadcast_to(np.eye(4) * var, (len(xy), 4, 4)).copy()
    return pack_states(x, P)


def test_position_cost_gates_by_mahalanobis_and_transit_time() -> None:
    p = PositionParams()
    own = _rows([[10.0, 5.0]])
    remote = _rows([[10.3, 5.1], [20.0, 5.0]])  # the same person 0.3 m off; one 10 m away
    t = np.full(1, 5.0), np.full(2, 5.0)  # states and last updates at the association time
    cost = position_cost(own, t[0], t[0], remote, t[1], t[1], 5.0, p)
    assert np.isfinite(cost[0, 0]) and cost[0, 0] < p.weight
    assert cost[0, 1] == np.inf
    # seen 8 s apart: 10 m in 8 s is a plausible walk, 30 m is not
    far = _rows([[40.0, 5.0]])
    c = position_cost(
        own,
        np.zeros(1),
        np.zeros(1),
        np.vstack([remote[1:], far]),
        np.full(2, 8.0),
        np.full(2, 8.0),
        8.0,
        p,
    )
    assert c[0, 0] == 0.0 and c[0, 1] == np.inf
    strict = position_cost(
        own,
        np.zeros(1),
        np.zeros(1),
        np.vstack([remote[1:], far]),
        np.full(2, 8.0),
        np.full(2, 8.0),
        8.0,
        p,
        evidence_only=True,
    )
    assert (strict == np.inf).all()  # positions only: a plausible transit is no evidence
    # no ground state: neither gated nor charged (but no evidence for the positions policy)
    nan = np.full((1, 7), np.nan)
    assert position_cost(own, t[0], t[0], nan, t[0], t[0], 5.0, p)[0, 0] == 0.0
    assert position_cost(own, t[0], t[0], nan, t[0], t[0], 5.0, p, True)[0, 0] == np.inf
    # a 5 s old remote state is predicted (its uncertainty grows) rather than compared as is
    old = position_cost(own, t[0], t[0], remote, np.zeros(2), t[1], 5.0, p)
    assert 0 < old[0, 1] < np.inf


def _gallery(ground: np.ndarray | None, k: int = 3) -> GalleryMessage:
    return GalleryMessage(
        sender=1,
        batch=2,
        created_at=4.0,
        local_ids=np.arange(1, k + 1),
        global_ids=np.arange(1, k + 1),
        first_seen=np.zeros(k),
        last_seen=np.ones(k),
        boxes=np.zeros((k, 4), np.float32),
        counts=np.zeros((k, 0), np.int64),
        bins=np.zeros((k, 0, 0), np.float32),
        precision="fp16",
        ground=ground,
    )


def test_ground_block_round_trips_and_costs_18_bytes_per_track() -> None:
    g = np.array(
        [[12.25, -3.5, 1.25, 0.5, 0.09, 0.01, 0.16], [np.nan] * 7, [1e3, 2, 0, 0, 2e5, 0, 1]]
    )
    msg = _gallery(g)
    data = msg.encode()
    assert len(data) == GALLERY_HEADER_BYTES + 3 * (gallery_track_bytes(0) + GROUND_RECORD_BYTES)
    assert GROUND_RECORD_BYTES == 18
    back = decode_message(data)
    assert isinstance(back, GalleryMessage) and back.ground is not None
    np.testing.assert_array_equal(back.ground[0, :2], [12.25, -3.5])  # f32 positions
    np.testing.assert_allclose(back.ground[0, 2:], g[0, 2:], rtol=1e-3)  # f16 the rest
    assert np.isnan(back.ground[1]).all()
    assert back.ground[2, 4] == pytest.approx(65000.0, rel=1e-3)  # clipped to fp16's range
    assert (
        _gallery(None).encode()[2] == 2 and decode_message(_gallery(None).encode()).ground is None
    )


def test_version_1_messages_still_decode() -> None:
    data = bytearray(_gallery(None).encode())
    data[2] = 1
    back = decode_message(bytes(data))
    assert isinstance(back, GalleryMessage) and back.ground is None and len(back) == 3


class _Net:
    def __init__(self) -> None:
        self.sent: list[tuple[str, bytes, str]] = []

    def send(self, src: str, payload: bytes, kind: str) -> None:
        self.sent.append((src, payload, kind))


def _agent(index: int, policy: str, states: dict[int, list[float]], net: _Net) -> FusionAgent:
    cfg = FusionConfig(policy=policy, period_frames=1, min_track_features=1, position_gating=True)
    agent = FusionAgent(index, f"n{index}", cfg, net, np.random.default_rng(index))  # type: ignore[arg-type]
    ids = np.array(sorted(states))
    agent.ground_fn = lambda: (ids, _rows([states[i] for i in ids]))
    return agent


def _observe(agent: FusionAgent, feats: np.ndarray, n_frames: int = 3) -> None:
    k = len(feats)
    for f in range(1, n_frames + 1):
        dets = Detections(np.tile([100.0, 100, 20, 50], (k, 1)), np.ones(k), feats)
        out = TrackFrame(np.arange(1, k + 1), dets.boxes, np.arange(k))
        agent.observe(f, 0.2 * f, out, dets)


@pytest.mark.parametrize("policy", ["mean", "positions"])
def test_gating_rejects_a_look_alike_10_m_away_and_accepts_the_same_person(policy: str) -> None:
    """Camera A sees person P at (10, 5). Camera B sees P at (10.2, 5.1) and, 10 m away, a
    look-alike with P's very appearance: only (A:1, B:1) is united."""
    rng = np.random.default_rng(1)
    f = rng.normal(size=(1, 16)).astype(np.float32)
    f /= np.linalg.norm(f)
    net = _Net()
    a = _agent(0, policy, {1: [10.0, 5.0]}, net)
    b = _agent(1, policy, {1: [10.2, 5.1], 2: [20.2, 5.1]}, net)
    _observe(a, f)
    _observe(b, np.vstack([f, f]))
    b.tick(3, 0.6)
    ((src, payload, kind),) = [m for m in net.sent if m[0] == "n1"]
    a.receive(Delivery(0, src, "n0", kind, payload, 0.6, 0.65, 1))
    a.tick(3, 0.6)
    assert a.labels.find((0, 1)) == a.labels.find((1, 1))
    assert a.labels.find((1, 2)) != a.labels.find((0, 1))
    msg = decode_message(payload)
    assert isinstance(msg, GalleryMessage) and msg.ground is not None
    if policy == "positions":  # compact (version 4): 28 + 2 x (16 + 1 + 18), no aliases yet
        assert msg.bins.shape == (2, 0, 0) and msg.compact
        assert len(payload) == GALLERY_HEADER_BYTES + 2 * (
            compact_track_bytes(0) + GROUND_RECORD_BYTES
        )
        assert len(payload) == 98
    else:
        assert not msg.compact and len(payload) > GALLERY_HEADER_BYTES + 2 * (
            gallery_track_bytes(0) + GROUND_RECORD_BYTES
        )
