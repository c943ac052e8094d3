"""Galleries cached still encoded: same views as eager decoding, superseded ones never decoded."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.fusion.cache import GalleryCache
from simnet.fusion.messages import FeatureBlock, GalleryMessage, decode_message


def _message(rng: np.random.Generator, batch: int, ids: list[int], t: float, sparse: bool):
    k = len(ids)
    counts = rng.integers(0, 3, (k, 4)) if sparse else np.full((k, 4), 2)
    bins = rng.standard_normal((k, 4, 16)).astype(np.float32) * (counts > 0)[..., None]
    return GalleryMessage(
        sender=3,
        batch=batch,
        created_at=t,
        local_ids=np.array(ids, np.int64),
        global_ids=np.array(ids, np.int64) + 3_000_000,
        first_seen=np.full(k, t - 1.0),
        last_seen=np.full(k, t),
        boxes=np.zeros((k, 4), np.float32),
        counts=counts,
        bins=bins,
        precision="fp16",
        sparse=sparse,
    ).encode()


@pytest.mark.parametrize("sparse", [False, True])
def test_lazy_views_equal_eager_views(sparse: bool) -> None:
    rng = np.random.default_rng(3)
    eager, lazy = GalleryCache(ttl=5.0), GalleryCache(ttl=5.0)
    t = 0.0
    for batch in range(1, 30):
        t += 0.7
        ids = sorted(rng.choice(12, int(rng.integers(1, 6)), replace=False).tolist())
        data = _message(rng, batch, ids, t, sparse)
        e, lz = decode_message(data), decode_message(data, lazy=True)
        assert lz.features is not None and e.features is None
        assert lz.bins.shape == e.bins.shape
        args = (e.batch, e.local_ids, e.first_seen, e.last_seen)
        assert eager.update(*args, e.bins, e.counts) == lazy.update(*args, lz.features, lz.counts)
        if batch % 4 == 0:  # viewed now and then, expiring old tracks
            a, b = eager.view(t), lazy.view(t)
            assert a is not None and b is not None
            for name in ("local_ids", "first_seen", "last_seen", "bins", "counts"):
                np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    # a stale batch is ignored by both
    assert not lazy.update(3, np.array([1]), np.zeros(1), np.zeros(1), lz.features, lz.counts)


def test_superseded_gallery_is_never_decoded(monkeypatch: pytest.MonkeyPatch) -> None:
    rng = np.random.default_rng(4)
    decoded: list[int] = []
    original = FeatureBlock.decode

    def counting(self: FeatureBlock) -> np.ndarray:
        decoded.append(self.n_tracks)
        return original(self)

    monkeypatch.setattr(FeatureBlock, "decode", counting)
    cache = GalleryCache(ttl=100.0)
    for batch, ids in enumerate([[1, 2], [1, 2], [1, 2, 5]], start=1):
        m = decode_message(_message(rng, batch, ids, float(batch), False), lazy=True)
        cache.update(m.batch, m.local_ids, m.first_seen, m.last_seen, m.features, m.counts)
    assert decoded == []  # nothing decoded before a view
    assert cache._view is not None and cache._view.bins.shape == (0, 4, 16)  # nor allocated
    view = cache.view(3.0)
    assert decoded == [3]  # only the last message: it holds the latest gallery of every track
    assert view is not None and view.local_ids.tolist() == [1, 2, 5]
    assert len(cache._blocks) == 0
