"""Gallery messages that repeat their sender's last records: received from the header alone,
with the same cache contents, labels and counters as decoding them."""

from __future__ import annotations

import numpy as np
import pytest

import simnet.fusion.agent as agent_module
from simnet.fusion.agent import FusionAgent
from simnet.fusion.cache import GalleryCache
from simnet.fusion.config import FusionConfig
from simnet.fusion.messages import ALIAS_DTYPE, GalleryMessage, decode_message, dense_gallery
from simnet.network.base import Delivery

SENDER = 3


def _message(
    rng: np.random.Generator,
    batch: int,
    ids: list[int],
    last: float,
    *,
    sparse: bool = False,
    ground: bool = False,
    aliases: int = 0,
) -> bytes:
    """A gallery of ``ids`` (4 slots x 8 features, fresh random features every call)."""
    k = len(ids)
    counts = np.full((k, 4), 2)
    alias = np.zeros(aliases, ALIAS_DTYPE)
    alias["row"], alias["node"], alias["track"] = 0, 7, np.arange(aliases) + 1
    return GalleryMessage(
        sender=SENDER,
        batch=batch,
        created_at=0.5 * batch,
        local_ids=np.array(ids, np.int64),
        global_ids=np.array(ids, np.int64) + SENDER * 1_000_000,
        first_seen=np.full(k, -2.0),
        last_seen=np.full(k, last),
        boxes=np.zeros((k, 4), np.float32),
        counts=counts,
        bins=rng.standard_normal((k, 4, 8)).astype(np.float32),
        aliases=alias,
        precision="fp16",
        sparse=sparse,
        ground=np.zeros((k, 7)) if ground else None,
    ).encode()


def _script(rng: np.random.Generator) -> list[bytes]:
    """Repeats, changed lifetimes, a new track, a stale batch and a repeat after it."""
    out = []
    for batch, ids, last in [
        (1, [1, 2], -1.0),
        (2, [1, 2], -1.0),  # repeat
        (3, [1, 2], -1.0),  # repeat
        (4, [1, 2], 0.5),  # lifetimes changed
        (5, [1, 2], 0.5),  # repeat
        (4, [1, 2], 0.5),  # stale repeat
        (6, [1, 2, 5], 0.5),  # a new track
        (7, [1, 2, 5], 0.5),  # repeat
        (9, [1, 2, 5], 0.5),  # repeat
        (10, [1, 2, 5], 0.5),  # repeat, after a view that expired every track
    ]:
        out.append(_message(rng, batch, ids, last))
    return out


def test_dense_gallery_reads_the_header_and_features_as_decode_does() -> None:
    rng = np.random.default_rng(1)
    data = _message(rng, 5, [1, 2, 9], 1.0, aliases=2)
    head = dense_gallery(data)
    assert head is not None
    sender, batch, block = head
    full = decode_message(data, lazy=True)
    assert (sender, batch) == (SENDER, 5)
    assert full.features is not None and block.offset == full.features.offset
    np.testing.assert_array_equal(block.decode(), full.features.decode())
    # everything else goes through decode_message
    for other in (
        _message(rng, 5, [1, 2], 1.0, sparse=True),
        _message(rng, 5, [1, 2], 1.0, ground=True),
        data[:-1],  # truncated
        data + b"\0",  # too long
        b"SN" + bytes(40),
    ):
        assert dense_gallery(other) is None


def test_renewed_cache_equals_updated_cache() -> None:
    rng = np.random.default_rng(2)
    plain, fast = GalleryCache(ttl=3.0), GalleryCache(ttl=3.0)
    renewed = []
    for step, data in enumerate(_script(rng)):
        m = decode_message(data, lazy=True)
        args = (m.batch, m.local_ids, m.first_seen, m.last_seen, m.features, m.counts)
        used = plain.update(*args)
        head = dense_gallery(data)
        assert head is not None
        got = fast.renew(head[1], head[2])
        renewed.append(got is not None)
        if got is None:
            got = fast.update(*args)
        assert got == used
        if step in (2, 6, 8):  # viewed now and then; at 4.5 s every track expires
            a, b = plain.view(0.5 * m.batch), fast.view(0.5 * m.batch)
            assert a is not None and b is not None
            for name in ("local_ids", "first_seen", "last_seen", "bins", "counts"):
                np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    # the first message, changed lifetimes, a new track and a repeat after the expiry are
    # decoded; the other repeats are renewed (a view that expires nothing keeps the rows)
    assert renewed == [False, True, True, False, True, True, False, True, True, False]


def _agent() -> FusionAgent:
    cfg = FusionConfig(policy="orientation", bins=4, precision="fp16")
    return FusionAgent(0, "n0", cfg, object(), np.random.default_rng(0))  # type: ignore[arg-type]


def test_agent_receives_repeats_as_if_decoded(monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(3)
    script = _script(rng) + [_message(rng, 10, [1, 2, 5], 0.5, aliases=3)] * 2
    fast, plain = _agent(), _agent()
    monkeypatch.setattr(plain, "_renew_gallery", lambda data: False)
    renewed = []
    original = fast._renew_gallery

    def counting(data: bytes) -> bool:
        renewed.append(original(data))
        return renewed[-1]

    monkeypatch.setattr(fast, "_renew_gallery", counting)
    for i, data in enumerate(script):
        for agent in (fast, plain):
            agent.receive(Delivery(i, "n3", "n0", "gallery", data, 0.0, 0.0, 1))
    assert sum(renewed) == 7  # the repeats (the stale one included)
    assert vars(fast.stats) == vars(plain.stats)
    assert fast.dirty == plain.dirty
    assert fast.labels.snapshot() == plain.labels.snapshot()
    a, b = fast.remote[SENDER].view(5.0), plain.remote[SENDER].view(5.0)
    assert a is not None and b is not None
    for name in ("local_ids", "first_seen", "last_seen", "bins", "counts"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


class _Capture:
    """The part of a network the broadcast layer uses: records what is sent."""

    def __init__(self) -> None:
        self.sent: list[bytes] = []

    def send(self, node_id: str, payload: bytes, kind: str) -> None:
        self.sent.append(payload)


def _sender(seed: int) -> tuple[FusionAgent, _Capture]:
    net = _Capture()
    cfg = FusionConfig(
        policy="orientation", bins=4, precision="fp16", refresh_every=1, min_track_features=1
    )
    agent = FusionAgent(0, "n0", cfg, net, np.random.default_rng(seed))  # type: ignore[arg-type]
    return agent, net


def test_resent_gallery_is_the_fresh_encoding(monkeypatch: pytest.MonkeyPatch) -> None:
    stamped = []
    original = agent_module.restamp

    def counting(data: bytes, batch: int, created_at: float) -> bytes:
        stamped.append(batch)
        return original(data, batch, created_at)

    monkeypatch.setattr(agent_module, "restamp", counting)
    fast, fast_net = _sender(5)
    plain, plain_net = _sender(5)
    rng = np.random.default_rng(6)
    feats = rng.standard_normal((3, 16)).astype(np.float32)
    for agent in (fast, plain):  # three tracks, then batches with and without changes
        agent.book.add(1, 0.1, np.array([1, 2, 3]), np.ones((3, 4)), feats, np.full(3, 0.2))
    for frame in range(10, 80, 10):
        t = frame / 10.0
        for agent in (fast, plain):
            if frame == 40:  # a track seen again: the book changes
                agent.book.add(frame, t, np.array([2]), np.ones((1, 4)), feats[:1], np.ones(1))
            if frame == 60:  # a remote label joins track 3: its evidence changes
                agent.labels.add_link((0, 3), (4, 9))
            if agent is plain:
                agent._last_gallery = None  # always encoded afresh
            agent.tick(frame, t)
    assert len(fast_net.sent) == 7 and fast_net.sent == plain_net.sent
    assert stamped == [2, 3, 5, 7]  # not after the book or the labels changed
    first = decode_message(fast_net.sent[0])
    again = decode_message(fast_net.sent[1])
    assert isinstance(first, GalleryMessage) and isinstance(again, GalleryMessage)
    assert (again.batch, again.created_at) == (first.batch + 1, 2.0)
    np.testing.assert_array_equal(again.bins, first.bins)
