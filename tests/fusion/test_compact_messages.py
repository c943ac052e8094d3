"""Compact gallery messages (wire version 4, the ``positions`` policy): exact round trips
and hand-computed sizes."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from simnet.fusion.messages import (
    ALIAS_DTYPE,
    COMPACT_VERSION,
    DetectionMessage,
    GalleryMessage,
    MessageFormatError,
    compact_track_bytes,
    decode_message,
)


def _positions_message(compact: bool = True) -> GalleryMessage:
    """Three tracks, no features, a ground state for two of them, three aliases."""
    ground = np.array(
        [
            [12.25, -3.5, 1.25, 0.5, 0.09, 0.01, 0.16],
            [np.nan] * 7,
            [-140.75, 220.5, -0.75, 0.0, 4.0, -0.25, 2.5],
        ]
    )
    return GalleryMessage(
        sender=3,
        batch=17,
        created_at=42.4,
        local_ids=np.array([5, 9, 70_001]),
        global_ids=np.array([3_000_005, 1_000_002, 3_070_001]),
        first_seen=np.array([1.5, 30.25, 41.0]),
        last_seen=np.array([42.25, 40.0, 42.25]),
        boxes=np.array([[1, 2, 3, 4], [5, 6, 7, 8], [9, 10, 11, 12]], np.float32),
        counts=np.zeros((3, 0), np.int64),
        bins=np.zeros((3, 0, 0), np.float32),
        aliases=np.array([(0, 1, 2), (0, 4, 999_999), (2, 4095, 0)], ALIAS_DTYPE),
        precision="fp16",
        ground=ground,
        compact=compact,
    )


def test_positions_message_size_is_hand_computed() -> None:
    # header 28 | 3 tracks x (local u32 + global i32 + first f32 + last f32 = 16)
    # | 3 alias counts (u8) | 3 alias keys (u32) | 3 ground records (2 f32 + 5 f16 = 18)
    data = _positions_message().encode()
    assert len(data) == 28 + 3 * 16 + 3 + 3 * 4 + 3 * 18 == 145
    assert compact_track_bytes(0) == 17
    # the same message in version 2: 28 + 3 x 36 (box included, i64 global id)
    # + 3 x 8 (row u16, node u16, track u32) + 3 x 18
    assert len(_positions_message(compact=False).encode()) == 28 + 108 + 24 + 54 == 214


def test_compact_round_trip_keeps_every_field_a_receiver_uses() -> None:
    msg = _positions_message()
    data = msg.encode()
    assert data[2] == COMPACT_VERSION == 4
    back = decode_message(data)
    assert isinstance(back, GalleryMessage) and back.compact
    assert (back.sender, back.batch, back.created_at, len(back)) == (3, 17, 42.4, 3)
    np.testing.assert_array_equal(back.local_ids, msg.local_ids)
    np.testing.assert_array_equal(back.global_ids, msg.global_ids)
    np.testing.assert_array_equal(back.first_seen, msg.first_seen)  # exact in f32
    np.testing.assert_array_equal(back.last_seen, msg.last_seen)
    assert back.aliases.tolist() == msg.aliases.tolist()
    assert np.isnan(back.boxes).all() and back.boxes.shape == (3, 4)  # not sent
    assert back.bins.shape == (3, 0, 0) and back.counts.shape == (3, 0)
    assert back.ground is not None
    np.testing.assert_array_equal(back.ground[[0, 2], :2], msg.ground[[0, 2], :2])  # f32
    np.testing.assert_allclose(back.ground[[0, 2], 2:], msg.ground[[0, 2], 2:], rtol=1e-3)
    assert np.isnan(back.ground[1]).all()


def test_compact_message_with_features_has_the_exact_size() -> None:
    """Two tracks, L = 2 slots of D = 4 fp16 values, no ground, no aliases:
    28 + 2 x (16 + 2 x 2) + 2 alias counts + 2 x 2 x 4 x 2 B of features = 102 bytes."""
    rng = np.random.default_rng(3)
    bins = rng.standard_normal((2, 2, 4)).astype(np.float16).astype(np.float32)
    msg = replace(
        _positions_message(),
        local_ids=np.array([1, 2]),
        global_ids=np.array([1, 2]),
        first_seen=np.zeros(2),
        last_seen=np.ones(2),
        boxes=np.zeros((2, 4), np.float32),
        counts=np.array([[1, 2], [65535, 0]]),
        bins=bins,
        aliases=np.zeros(0, ALIAS_DTYPE),
        ground=None,
    )
    data = msg.encode()
    assert len(data) == 102
    back = decode_message(data)
    assert isinstance(back, GalleryMessage) and back.ground is None
    np.testing.assert_array_equal(back.bins, bins)  # fp16 values survive exactly
    assert back.counts.tolist() == [[1, 2], [65535, 0]]


def test_aliases_come_back_grouped_by_track() -> None:
    shuffled = np.array([(2, 7, 1), (0, 1, 2), (2, 3, 4), (0, 5, 6)], ALIAS_DTYPE)
    back = decode_message(replace(_positions_message(), aliases=shuffled).encode())
    assert isinstance(back, GalleryMessage)
    assert back.aliases.tolist() == [(0, 1, 2), (0, 5, 6), (2, 7, 1), (2, 3, 4)]


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("global_ids", np.array([2**31, 1, 2])),
        ("aliases", np.array([(0, 4096, 1)], ALIAS_DTYPE)),
        ("aliases", np.array([(1, 2, 1 << 20)], ALIAS_DTYPE)),
        ("aliases", np.array([(3, 2, 1)], ALIAS_DTYPE)),
    ],
)
def test_what_the_compact_fields_cannot_hold_is_refused(field: str, value: np.ndarray) -> None:
    with pytest.raises(ValueError):
        replace(_positions_message(), **{field: value}).encode()


def test_bad_compact_bytes_are_refused() -> None:
    data = _positions_message().encode()
    with pytest.raises(MessageFormatError):
        decode_message(data[:-1])
    bad = bytearray(data)
    bad[28 + 3 * 16] = 5  # the first track's alias count no longer adds up to n_aliases
    with pytest.raises(MessageFormatError):
        decode_message(bytes(bad))


def test_detection_messages_have_no_version_4() -> None:
    msg = DetectionMessage(
        0, 1, 0.2, np.array([1]), np.zeros((1, 4), np.float32), np.ones(1, np.float32),
        np.full(1, np.nan, np.float32), np.zeros((1, 0), np.float32),
    )  # fmt: skip
    data = bytearray(msg.encode())
    data[2] = COMPACT_VERSION
    with pytest.raises(MessageFormatError):
        decode_message(bytes(data))
