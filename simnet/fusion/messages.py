"""Wire format of the messages nodes exchange (no pickle; versioned, little-endian).

Gallery message layout::

    header   magic "SG" | version u8 | kind u8 | sender u16 | batch u32 | created_at f64
             | n_tracks u16 | bins L u8 | dim D u16 | precision u8            (24 bytes)
    per track  local_id u32 | global_id i64 | last_frame u32 | box 4×f32 | counts L×u16
    features   fp32/fp16: n_tracks×L×D values;
               int8: n_tracks×L scales f32, then n_tracks×L×D int8 (value = q × scale)

Its size is what the network and every bandwidth figure use: ``len(msg.encode())``.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

import numpy as np

MAGIC = b"SG"
VERSION = 1
KIND_CODES = {"gallery": 1, "detections": 2, "control": 3}
PRECISIONS = {"fp32": 0, "fp16": 1, "int8": 2}
_HEADER = struct.Struct("<2sBBHIdHBHB")
HEADER_BYTES = _HEADER.size


def track_field_bytes(n_bins: int) -> int:
    """Bytes of the per-track fields (ids, last frame, box, counts)."""
    return 4 + 8 + 4 + 16 + 2 * n_bins


def feature_bytes(n_bins: int, dim: int, precision: str) -> int:
    """Bytes of one track's features at ``precision``."""
    if precision == "int8":
        return n_bins * (4 + dim)
    return n_bins * dim * (4 if precision == "fp32" else 2)


class MessageFormatError(ValueError):
    """Bytes that are not a valid message."""


@dataclass(frozen=True)
class GalleryMessage:
    """A node's galleries of its current tracks.

    Attributes
    ----------
    sender : int
        Index of the sending node in the scenario's sensor list.
    batch : int
        Fusion batch number at the sender.
    created_at : float
        Simulated time of creation, s.
    local_ids : ndarray, shape (k,), int64
    global_ids : ndarray, shape (k,), int64
    last_frames : ndarray, shape (k,), int64
    boxes : ndarray, shape (k, 4), float32
    counts : ndarray, shape (k, L), int64
    bins : ndarray, shape (k, L, D), float32
    precision : str
        ``fp32``, ``fp16`` or ``int8``.
    """

    sender: int
    batch: int
    created_at: float
    local_ids: np.ndarray
    global_ids: np.ndarray
    last_frames: np.ndarray
    boxes: np.ndarray
    counts: np.ndarray
    bins: np.ndarray
    precision: str = "fp32"

    def __len__(self) -> int:
        return len(self.local_ids)

    def encode(self) -> bytes:
        """The message as bytes."""
        k, n_bins, dim = self.bins.shape
        head = _HEADER.pack(
            MAGIC,
            VERSION,
            KIND_CODES["gallery"],
            self.sender,
            self.batch,
            self.created_at,
            k,
            n_bins,
            dim,
            PRECISIONS[self.precision],
        )
        rec = np.zeros(k, dtype=_track_dtype(n_bins))
        rec["local_id"] = self.local_ids
        rec["global_id"] = self.global_ids
        rec["last_frame"] = self.last_frames
        rec["box"] = self.boxes
        rec["counts"] = np.minimum(self.counts, 65535)
        return head + rec.tobytes() + _encode_features(self.bins, self.precision)

    @classmethod
    def decode(cls, data: bytes) -> GalleryMessage:
        """Parse bytes made by :meth:`encode`."""
        if len(data) < HEADER_BYTES:
            raise MessageFormatError(f"message of {len(data)} bytes is shorter than its header")
        magic, version, kind, sender, batch, created, k, n_bins, dim, prec = _HEADER.unpack_from(
            data
        )
        if magic != MAGIC or version != VERSION or kind != KIND_CODES["gallery"]:
            raise MessageFormatError("not a version-1 gallery message")
        precision = {v: p for p, v in PRECISIONS.items()}.get(prec)
        if precision is None:
            raise MessageFormatError(f"unknown precision code {prec}")
        tdt = _track_dtype(n_bins)
        off = HEADER_BYTES
        expected = off + k * tdt.itemsize + k * feature_bytes(n_bins, dim, precision)
        if len(data) != expected:
            raise MessageFormatError(f"gallery message has {len(data)} bytes, expected {expected}")
        rec = np.frombuffer(data, dtype=tdt, count=k, offset=off)
        off += k * tdt.itemsize
        bins = _decode_features(data, off, k, n_bins, dim, precision)
        return cls(
            sender,
            batch,
            created,
            rec["local_id"].astype(np.int64),
            rec["global_id"].astype(np.int64),
            rec["last_frame"].astype(np.int64),
            rec["box"].astype(np.float32),
            rec["counts"].astype(np.int64),
            bins,
            precision,
        )


def _track_dtype(n_bins: int) -> np.dtype:
    return np.dtype(
        [
            ("local_id", "<u4"),
            ("global_id", "<i8"),
            ("last_frame", "<u4"),
            ("box", "<f4", (4,)),
            ("counts", "<u2", (n_bins,)),
        ]
    )


def _encode_features(bins: np.ndarray, precision: str) -> bytes:
    if precision == "fp32":
        return np.ascontiguousarray(bins, dtype="<f4").tobytes()
    if precision == "fp16":
        return np.ascontiguousarray(bins, dtype="<f2").tobytes()
    # int8 with one scale per vector: q = round(v / s), s = max|v| / 127
    scale = np.abs(bins).max(axis=-1) / 127.0
    safe = np.where(scale > 0, scale, 1.0)
    q = np.clip(np.rint(bins / safe[..., None]), -127, 127).astype(np.int8)
    return scale.astype("<f4").tobytes() + q.tobytes()


def _decode_features(
    data: bytes, off: int, k: int, n_bins: int, dim: int, precision: str
) -> np.ndarray:
    n = k * n_bins * dim
    if precision == "fp32":
        return np.frombuffer(data, "<f4", n, off).reshape(k, n_bins, dim).astype(np.float32)
    if precision == "fp16":
        return np.frombuffer(data, "<f2", n, off).reshape(k, n_bins, dim).astype(np.float32)
    scale = np.frombuffer(data, "<f4", k * n_bins, off).reshape(k, n_bins)
    q = np.frombuffer(data, np.int8, n, off + 4 * k * n_bins).reshape(k, n_bins, dim)
    return (q.astype(np.float32) * scale[..., None]).astype(np.float32)
