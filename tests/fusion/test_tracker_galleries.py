"""The galleries a node sends are its tracker's own (the RBPF's most likely particle).

Hand-built case: two people far apart walk right for eight frames, each detection with a
known unit feature and keypoints whose S2T ratio is +0.5 or -0.5 (bins 4 and 1 of the six
uniform bins over [-1, 1]). The association is unambiguous, so every particle holds the
same history and the expected bins are plain means of the hand-set features over all
eight frames — including the first two, before the tracks are confirmed and reported,
which a parallel accumulation of the reported matches (the ``book`` source) misses.
"""

from __future__ import annotations

import numpy as np

from simnet.fusion.agent import FusionAgent, tracker_gallery_fits
from simnet.fusion.config import FusionConfig
from simnet.fusion.messages import GalleryMessage, decode_message
from trackers import make_tracker
from trackers.gallery import GallerySpec
from trackers.types import Detections

N_FRAMES = 8
D = 4


class _Capture:
    """The part of a network the broadcast layer uses: records what is sent."""

    def __init__(self) -> None:
        self.sent: list[tuple[str, bytes, str]] = []

    def send(self, node_id: str, payload: bytes, kind: str) -> None:
        self.sent.append((node_id, payload, kind))


def _keypoints(left: float, top: float, half_width: float) -> np.ndarray:
    """Shoulders 10 px and hips 40 px below ``top``; S2T = 2·half_width / 30."""
    cx = left + 20.0
    return np.array(
        [
            [cx + half_width, top + 10, 1.0],  # right shoulder
            [cx - half_width, top + 10, 1.0],  # left shoulder
            [cx + half_width, top + 40, 1.0],  # right hip
            [cx - half_width, top + 40, 1.0],  # left hip
        ]
    )


def _features(k: int) -> np.ndarray:
    """Unit features ``(2, D)`` of the two people at frame ``k`` (0-based)."""
    a = np.array([1.0, 0.1 * k, 0.0, 0.0])
    b = np.array([0.0, 0.0, 1.0, 0.05 * (k % 3)])
    f = np.stack([a, b])
    return (f / np.linalg.norm(f, axis=1, keepdims=True)).astype(np.float32)


def _s2t_sign(k: int) -> np.ndarray:
    """Person 0 alternates +0.5 / -0.5; person 1 is always -0.5."""
    return np.array([0.5 if k % 2 == 0 else -0.5, -0.5])


def _frame(k: int) -> Detections:
    boxes = np.array([[100.0 + 2 * k, 100.0, 40.0, 100.0], [600.0 - 2 * k, 120.0, 40.0, 100.0]])
    half = 15.0 * _s2t_sign(k)  # S2T = 2·half / 30
    kps = np.stack([_keypoints(b[0], b[1], h) for b, h in zip(boxes, half, strict=True)])
    return Detections(boxes, np.array([0.9, 0.8]), _features(k), kps)


def _expected(person: int, frames: range) -> tuple[np.ndarray, np.ndarray]:
    """Bins ``(6, D)`` and counts ``(6,)`` of one person's features over ``frames``."""
    bins, counts = np.zeros((6, D)), np.zeros(6, np.int64)
    for k in frames:
        b = 4 if _s2t_sign(k)[person] > 0 else 1
        bins[b] += _features(k)[person]
        counts[b] += 1
    return bins / np.maximum(counts, 1)[:, None], counts


def _run(policy: str, source: str = "tracker", name: str = "pos-ori", **fusion):
    params = {"n_particles": 5} if name == "pos-ori" else {}
    tracker = make_tracker(name, params, rng=np.random.default_rng(3))
    cfg = FusionConfig(
        policy=policy,
        precision="fp32",
        min_track_features=1,
        updated_only=False,
        gallery_source=source,
        **fusion,
    )
    net = _Capture()
    agent = FusionAgent(0, "cam0", cfg, net, np.random.default_rng(0))  # type: ignore[arg-type]
    uses = agent.use_tracker_galleries(tracker.gallery_spec(), tracker.gallery)
    for k in range(N_FRAMES):
        dets = _frame(k)
        out = tracker.step(dets, 0.1)
        agent.observe(k + 1, 0.1 * (k + 1), out, dets)
    agent.tick(N_FRAMES, 0.1 * N_FRAMES)
    msgs = [decode_message(p) for _, p, kind in net.sent if kind == "gallery"]
    assert len(msgs) == 1 and isinstance(msgs[0], GalleryMessage)
    return tracker, msgs[0], uses


def _person_rows(tracker, msg: GalleryMessage) -> list[int]:
    """Message row of person 0 and person 1 (by the x of their last boxes)."""
    order = np.argsort(msg.boxes[:, 0])
    return [int(order[0]), int(order[1])]


def test_sent_orientation_gallery_is_the_best_particles_gallery() -> None:
    tracker, msg, uses = _run("orientation")
    assert uses
    snap = tracker.gallery()
    assert sorted(msg.local_ids.tolist()) == sorted(snap.track_ids.tolist())
    # the best particle's pool rows, read directly
    state = tracker._state
    ref = state.ref[tracker._best]
    rows = ref[(ref >= 0) & (state.pool.hits[np.maximum(ref, 0)] >= 3)]
    assert len(rows) == 2 == len(msg.local_ids)
    for i, tid in enumerate(msg.local_ids.tolist()):
        j = snap.track_ids.tolist().index(tid)
        np.testing.assert_array_equal(msg.bins[i], snap.bins[j])
        np.testing.assert_array_equal(msg.counts[i], snap.counts[j])
    by_pool = {tuple(state.pool.gal_n[r, :-1].tolist()) for r in rows}
    assert by_pool == {tuple(c.tolist()) for c in msg.counts}
    # hand-computed: all eight frames, from the birth on
    for person, row in enumerate(_person_rows(tracker, msg)):
        bins, counts = _expected(person, range(N_FRAMES))
        np.testing.assert_array_equal(msg.counts[row], counts)
        np.testing.assert_allclose(msg.bins[row], bins, atol=1e-6)


def test_book_source_misses_the_features_before_confirmation() -> None:
    tracker, msg, uses = _run("orientation", source="book")
    assert not uses
    first_reported = 2  # min_hits = 3: reported from the third frame on
    for person, row in enumerate(_person_rows(tracker, msg)):
        bins, counts = _expected(person, range(first_reported, N_FRAMES))
        np.testing.assert_array_equal(msg.counts[row], counts)
        np.testing.assert_allclose(msg.bins[row], bins, atol=1e-6)
        full, _ = _expected(person, range(N_FRAMES))
        assert not np.allclose(msg.bins[row], full, atol=1e-3)


def test_mean_policy_sends_the_trackers_overall_mean() -> None:
    tracker, msg, uses = _run("mean")
    assert uses
    assert msg.bins.shape[1] == 1
    for person, row in enumerate(_person_rows(tracker, msg)):
        f = np.stack([_features(k)[person] for k in range(N_FRAMES)])
        assert msg.counts[row, 0] == N_FRAMES
        np.testing.assert_allclose(msg.bins[row, 0], f.mean(axis=0), atol=1e-6)


def test_appearance_tracker_sends_its_own_ring_buffer() -> None:
    """DeepSORT's ``full`` gallery (budget 100) is sent as it keeps it when the policy's
    budget is the same: all eight features, in ring order."""
    tracker, msg, uses = _run("full", name="appearance", full_budget=100)
    assert uses
    for person, row in enumerate(_person_rows(tracker, msg)):
        kept = msg.counts[row] > 0
        assert kept.sum() == N_FRAMES and kept[:N_FRAMES].all()
        want = np.stack([_features(k)[person] for k in range(N_FRAMES)])
        np.testing.assert_array_equal(msg.bins[row, :N_FRAMES], want)
    _, msg_book, uses = _run("full", source="book", name="appearance", full_budget=100)
    assert not uses and (msg_book.counts > 0).sum(axis=1).tolist() == [N_FRAMES - 2] * 2


def test_which_tracker_galleries_fit_a_policy() -> None:
    ori6 = GallerySpec("orientation", 6)
    assert tracker_gallery_fits(ori6, GallerySpec("orientation", 6))
    assert not tracker_gallery_fits(ori6, GallerySpec("orientation", 8))
    assert not tracker_gallery_fits(ori6, GallerySpec("orientation", 6, s2t_range=(-2.0, 2.0)))
    assert tracker_gallery_fits(ori6, GallerySpec("mean"))  # from the overall mean
    assert not tracker_gallery_fits(ori6, GallerySpec("full", budget=200))
    full100, full200 = GallerySpec("full", budget=100), GallerySpec("full", budget=200)
    assert not tracker_gallery_fits(full100, full200)
    assert not tracker_gallery_fits(None, GallerySpec("mean"))  # e.g. sort keeps none
    assert make_tracker("sort").gallery_spec() is None
