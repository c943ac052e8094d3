"""Wire format: round trips, precision bounds, exact sizes."""

from __future__ import annotations

import numpy as np
import pytest

from simnet.fusion.messages import (
    ALIAS_DTYPE,
    DETECTION_HEADER_BYTES,
    DETECTION_RECORD_BYTES,
    GALLERY_HEADER_BYTES,
    DetectionMessage,
    GalleryMessage,
    MessageFormatError,
    decode_message,
    gallery_track_bytes,
    vector_bytes,
)

PRECISIONS = ("fp32", "fp16", "int8")


def _unit(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    v = rng.standard_normal(shape).astype(np.float32)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _gallery(k: int = 4, L: int = 6, D: int = 32, precision: str = "fp32", sparse: bool = False):
    rng = np.random.default_rng(1)
    counts = rng.integers(0, 5, (k, L))
    bins = _unit(rng, (k, L, D)) * (counts > 0)[..., None]
    aliases = np.array([(0, 2, 7), (3, 1, 12)], ALIAS_DTYPE)
    return GalleryMessage(
        sender=2,
        batch=9,
        created_at=12.5,
        local_ids=np.arange(1, k + 1),
        global_ids=np.arange(1, k + 1) + 2_000_000,
        first_seen=np.linspace(0, 3, k),
        last_seen=np.linspace(4, 6, k),
        boxes=rng.uniform(0, 100, (k, 4)).astype(np.float32),
        counts=counts,
        bins=bins,
        aliases=aliases,
        precision=precision,
        sparse=sparse,
    )


@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("sparse", [False, True])
def test_gallery_round_trip(precision: str, sparse: bool) -> None:
    msg = _gallery(precision=precision, sparse=sparse)
    back = decode_message(msg.encode())
    assert isinstance(back, GalleryMessage)
    assert (back.sender, back.batch, back.created_at, back.precision, back.sparse) == (
        2,
        9,
        12.5,
        precision,
        sparse,
    )
    np.testing.assert_array_equal(back.local_ids, msg.local_ids)
    np.testing.assert_array_equal(back.global_ids, msg.global_ids)
    np.testing.assert_array_equal(back.counts, msg.counts)
    np.testing.assert_array_equal(back.aliases, msg.aliases)
    np.testing.assert_allclose(back.first_seen, msg.first_seen, rtol=1e-6)
    np.testing.assert_array_equal(back.boxes, msg.boxes)
    err = np.abs(back.bins - msg.bins).max()
    # fp32 exact; fp16 relative error 2^-11 of values <= 1; int8 half a step of max/127
    bound = {"fp32": 0.0, "fp16": 2.0**-11, "int8": 0.5 / 127 + 1e-7}[precision]
    assert err <= bound
    assert back.encode() == msg.encode() or precision != "fp32"


@pytest.mark.parametrize("precision", PRECISIONS)
def test_detection_round_trip(precision: str) -> None:
    rng = np.random.default_rng(3)
    n, D = 5, 16
    msg = DetectionMessage(
        sender=1,
        frame=40,
        time=3.9,
        track_ids=np.array([3, -1, 4, 5, -1]),
        boxes=rng.uniform(0, 50, (n, 4)).astype(np.float32),
        scores=rng.uniform(0, 1, n).astype(np.float32),
        s2t=np.array([0.5, np.nan, -0.3, 0.0, 1.2], np.float32),
        features=_unit(rng, (n, D)),
        aliases=np.array([(0, 0, 9)], ALIAS_DTYPE),
        precision=precision,
    )
    data = msg.encode()
    assert len(data) == (
        DETECTION_HEADER_BYTES + n * DETECTION_RECORD_BYTES + 8 + n * vector_bytes(D, precision)
    )
    back = decode_message(data)
    assert isinstance(back, DetectionMessage)
    np.testing.assert_array_equal(back.track_ids, msg.track_ids)
    np.testing.assert_array_equal(back.s2t, msg.s2t)  # NaN == NaN for assert_array_equal
    assert (
        np.abs(back.features - msg.features).max()
        <= {"fp32": 0, "fp16": 2**-11, "int8": 0.5 / 127 + 1e-7}[precision]
    )


@pytest.mark.parametrize("precision", PRECISIONS)
def test_orientation_gallery_size_is_exact(precision: str) -> None:
    k, L, D = 7, 6, 128
    msg = _gallery(k, L, D, precision)
    per_value = {"fp32": 4, "fp16": 2, "int8": 1}[precision]
    scales = 4 * k * L if precision == "int8" else 0
    expected = GALLERY_HEADER_BYTES + k * L * D * per_value + scales + k * (36 + 2 * L) + 8 * 2
    assert gallery_track_bytes(L) == 36 + 2 * L
    assert len(msg.encode()) == expected


def test_binned_size_does_not_grow_with_run_length_but_full_does() -> None:
    from simnet.fusion.book import TrackBook
    from trackers.gallery import GallerySpec

    rng = np.random.default_rng(0)
    sizes: dict[str, list[int]] = {"orientation": [], "full": []}
    for kind in sizes:
        book = TrackBook(GallerySpec(kind, 6, None, (-1.0, 1.0), 500), np.random.default_rng(1))
        for frame in range(1, 301):
            feats = _unit(rng, (3, 32))
            book.add(
                frame,
                frame / 10,
                np.array([1, 2, 3]),
                np.zeros((3, 4)),
                feats,
                rng.uniform(-1, 1, 3),
            )
            if frame % 50 == 0:
                rows = book.active_rows(frame, 10)
                bins, counts = book.bins(rows)
                msg = GalleryMessage(
                    0,
                    frame,
                    frame / 10,
                    book.ids[rows],
                    book.ids[rows],
                    book.first_seen[rows],
                    book.last_seen[rows],
                    book.boxes[rows],
                    counts,
                    bins,
                    precision="fp16",
                    sparse=kind == "full",
                )
                sizes[kind].append(len(msg.encode()))
    assert len(set(sizes["orientation"])) == 1
    assert all(b > a for a, b in zip(sizes["full"], sizes["full"][1:], strict=False))


@pytest.mark.parametrize(
    "data",
    [b"", b"SN", b"XX\x01\x01" + bytes(40), b"SN\x09\x01" + bytes(40), b"SN\x01\x07" + bytes(40)],
)
def test_bad_bytes_are_refused(data: bytes) -> None:
    with pytest.raises(MessageFormatError):
        decode_message(data)


def test_truncated_gallery_is_refused() -> None:
    data = _gallery().encode()
    with pytest.raises(MessageFormatError):
        decode_message(data[:-3])


@pytest.mark.parametrize("precision", PRECISIONS)
@pytest.mark.parametrize("with_extras", [False, True])
def test_observation_round_trip_and_exact_size(precision: str, with_extras: bool) -> None:
    from simnet.fusion.messages import (
        KEYPOINT_RECORD_BYTES,
        OBSERVATION_GROUND_BYTES,
        OBSERVATION_HEADER_BYTES,
        OBSERVATION_RECORD_BYTES,
        ObservationMessage,
    )

    rng = np.random.default_rng(3)
    n, D = 5, 32
    kp = rng.uniform(0, 900, (n, 4, 3)).astype(np.float32) if with_extras else None
    if kp is not None:
        kp[..., 2] = rng.uniform(0, 1, (n, 4))
    xy = rng.uniform(-50, 50, (n, 2)) if with_extras else None
    cov = None
    if xy is not None:
        xy[2] = np.nan  # a detection whose ground position could not be measured
        a = rng.uniform(0.1, 2.0, (n, 2, 2))
        cov = a @ np.swapaxes(a, 1, 2)
    msg = ObservationMessage(
        sender=3,
        frame=77,
        time=12.25,
        track_ids=np.array([4, -1, 9, 9, 1]),
        boxes=rng.uniform(0, 500, (n, 4)).astype(np.float32),
        scores=rng.uniform(0, 1, n).astype(np.float32),
        features=_unit(rng, (n, D)),
        keypoints=kp,
        ground_xy=xy,
        ground_cov=cov,
        precision=precision,
    )
    data = msg.encode()
    per_det = OBSERVATION_RECORD_BYTES + (
        KEYPOINT_RECORD_BYTES + OBSERVATION_GROUND_BYTES if with_extras else 0
    )
    assert (OBSERVATION_HEADER_BYTES, OBSERVATION_RECORD_BYTES) == (24, 24)
    assert (KEYPOINT_RECORD_BYTES, OBSERVATION_GROUND_BYTES) == (24, 14)
    assert len(data) == 24 + n * per_det + n * vector_bytes(D, precision)
    assert data[2] == 3  # wire version 3
    back = decode_message(data)
    assert isinstance(back, ObservationMessage)
    assert (back.sender, back.frame, back.time, back.precision) == (3, 77, 12.25, precision)
    np.testing.assert_array_equal(back.track_ids, msg.track_ids)
    np.testing.assert_array_equal(back.boxes, msg.boxes)
    bound = {"fp32": 0.0, "fp16": 2.0**-11, "int8": 0.5 / 127 + 1e-7}[precision]
    assert np.abs(back.features - msg.features).max() <= bound
    if not with_extras:
        assert back.keypoints is None and back.ground_xy is None and back.ground_cov is None
        return
    assert back.keypoints is not None and back.ground_xy is not None
    np.testing.assert_allclose(back.keypoints, kp, rtol=2.0**-11, atol=1e-3)
    np.testing.assert_allclose(back.ground_xy, xy, rtol=1e-6)  # f32 positions, NaN kept
    assert back.ground_cov is not None
    np.testing.assert_allclose(back.ground_cov[[0, 1, 3, 4]], cov[[0, 1, 3, 4]], rtol=2.0**-10)
    with pytest.raises(MessageFormatError):
        decode_message(data[:-1])
