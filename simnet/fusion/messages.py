"""Wire format of the messages nodes exchange: versioned, little-endian, no pickle.

Every message starts with a 4-byte prefix: magic ``"SN"``, version u8, kind u8.

Gallery message (kind 1)::

    prefix | sender u16 | batch u32 | created_at f64 | n_tracks u16 | slots L u16 | dim D u16
           | precision u8 | flags u8 | n_aliases u16                              (28 bytes)
    per track   local_id u32 | global_id i64 | first_seen f32 | last_seen f32 | box 4×f32
                | counts L×u16                                         (36 + 2L bytes)
    aliases     n_aliases × (track row u16 | node u16 | track u32)      (8 bytes each)
    ground      (flag 2, version 2) per track: position 2×f32 m | velocity 2×f16 m/s
                | covariance xx, xy, yy 3×f16 m² — the track's ground-plane state at
                ``created_at`` (NaN where a track has none)              (18 bytes each)
    features    dense:  n_tracks × L vectors
                sparse (flag 1, used by ``full`` galleries): only slots with count > 0,
                        in track order
                each vector D values: fp32 (4 B), fp16 (2 B) or int8 (1 B, with one f32
                scale per vector stored before the int8 block)

Compact gallery message (kind 1, version 4; the ``positions`` policy): the same header,
then only what a receiver uses — no box (a box in another camera's image means nothing to
the receiver), a 4-byte global id, and the aliases grouped by track::

    per track     local_id u32 | global_id i32 | first_seen f32 | last_seen f32
                  | counts L×u16                                        (16 + 2L bytes)
    alias counts  n_tracks × u8: aliases of each track, in track order
    aliases       n_aliases × key u32 = node · 2²⁰ + track             (4 bytes each)
    ground        as in version 2 (flag 2)                            (18 bytes each)
    features      as in version 2

A positions-only message (L = D = 0) costs 28 + 35 k + 4 a bytes for k tracks with a
aliases (version 2: 28 + 54 k + 8 a). The encoder refuses what the compact fields cannot
hold exactly (global ids outside int32, nodes ≥ 4096, tracks outside [0, 2²⁰), more than
255 aliases of a track).

Detection message (kind 2, the ``detections`` policy: every detection to the neighbours)::

    prefix | sender u16 | frame u32 | time f64 | n u16 | dim D u16 | precision u8
           | pad u8 | n_aliases u16                                          (24 bytes)
    per detection  track_id i32 (-1 = unassigned) | box 4×f32 | score f32 | s2t f32
                   (28 bytes; s2t NaN where undefined)
    aliases, then n feature vectors as above

Observation message (kind 3, version 3: a node's detections for the fusion centre of the
``central`` policy)::

    prefix | sender u16 | frame u32 | time f64 | n u16 | dim D u16 | precision u8
           | flags u8                                                        (24 bytes)
    per detection  track_id i32 (-1 = unassigned) | box 4×f32 | score f32      (24 bytes)
    keypoints   (flag 1) per detection (Rs, Ls, Rh, Lh) × (x, y, conf) 12×f16  (24 bytes)
    ground      (flag 2) per detection position 2×f32 m | covariance xx, xy, yy 3×f16 m²
                (NaN where the position cannot be measured)               (14 bytes)
    n feature vectors as above

``len(msg.encode())`` is the size the network carries and every bandwidth figure uses.

Version 2 added the ground block (flag 2); a version-1 message is a version-2 message
without it and is still decoded. Version 3 added the observation message (kind 3); gallery
and detection messages are still written as version 2, so their bytes are unchanged.
Version 4 added the compact gallery layout (written only when a message asks for it:
``GalleryMessage.compact``); versions 1 and 2 still decode.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

MAGIC = b"SN"
VERSION = 2  # of gallery and detection messages
OBSERVATION_VERSION = 3
COMPACT_VERSION = 4  # of compact gallery messages
VERSIONS = (1, 2, 3, 4)
KIND_GALLERY, KIND_DETECTIONS, KIND_OBSERVATIONS = 1, 2, 3
PRECISIONS = {"fp32": 0, "fp16": 1, "int8": 2}
_PRECISION_NAMES = {v: k for k, v in PRECISIONS.items()}
FLAG_SPARSE = 1
FLAG_GROUND = 2
FLAG_KEYPOINTS = 1  # observation messages
GROUND_DTYPE = np.dtype([("xy", "<f4", (2,)), ("vel", "<f2", (2,)), ("cov", "<f2", (3,))])
GROUND_RECORD_BYTES = GROUND_DTYPE.itemsize
FP16_MAX = 65000.0
_COMPACT_TRACK_BITS = 20  # compact alias key: node << 20 | track
_COMPACT_MAX_NODE = 1 << (32 - _COMPACT_TRACK_BITS)

_GALLERY_HEADER = struct.Struct("<2sBBHIdHHHBBH")
_DETECTION_HEADER = struct.Struct("<2sBBHIdHHBBH")
GALLERY_HEADER_BYTES = _GALLERY_HEADER.size
DETECTION_HEADER_BYTES = _DETECTION_HEADER.size
ALIAS_DTYPE = np.dtype([("row", "<u2"), ("node", "<u2"), ("track", "<u4")])
_DET_DTYPE = np.dtype([("track", "<i4"), ("box", "<f4", (4,)), ("score", "<f4"), ("s2t", "<f4")])
DETECTION_RECORD_BYTES = _DET_DTYPE.itemsize
_OBSERVATION_HEADER = struct.Struct("<2sBBHIdHHBB")
OBSERVATION_HEADER_BYTES = _OBSERVATION_HEADER.size
_OBS_DTYPE = np.dtype([("track", "<i4"), ("box", "<f4", (4,)), ("score", "<f4")])
OBSERVATION_RECORD_BYTES = _OBS_DTYPE.itemsize
KEYPOINT_RECORD_BYTES = 12 * 2
_OBS_GROUND_DTYPE = np.dtype([("xy", "<f4", (2,)), ("cov", "<f2", (3,))])
OBSERVATION_GROUND_BYTES = _OBS_GROUND_DTYPE.itemsize


class MessageFormatError(ValueError):
    """Bytes that are not a valid message."""


def gallery_track_bytes(n_slots: int) -> int:
    """Bytes of one track's fixed fields in a gallery message."""
    return _track_dtype(n_slots).itemsize


def compact_track_bytes(n_slots: int) -> int:
    """Bytes of one track's fixed fields in a compact (version 4) gallery message, its
    alias count included."""
    return _compact_track_dtype(n_slots).itemsize + 1


def vector_bytes(dim: int, precision: str) -> int:
    """Bytes of one feature vector of ``dim`` values (int8 includes its f32 scale)."""
    return {"fp32": 4 * dim, "fp16": 2 * dim, "int8": dim + 4}[precision]


@lru_cache(maxsize=64)
def _track_dtype(n_slots: int) -> np.dtype:
    """Record of one track in a version 1-2 gallery message (one dtype per slot count)."""
    return np.dtype(
        [
            ("local_id", "<u4"),
            ("global_id", "<i8"),
            ("first_seen", "<f4"),
            ("last_seen", "<f4"),
            ("box", "<f4", (4,)),
            ("counts", "<u2", (n_slots,)),
        ]
    )


@lru_cache(maxsize=64)
def _compact_track_dtype(n_slots: int) -> np.dtype:
    """Record of one track in a compact (version 4) gallery message."""
    return np.dtype(
        [
            ("local_id", "<u4"),
            ("global_id", "<i4"),
            ("first_seen", "<f4"),
            ("last_seen", "<f4"),
            ("counts", "<u2", (n_slots,)),
        ]
    )


def _empty_aliases() -> np.ndarray:
    return np.zeros(0, ALIAS_DTYPE)


@lru_cache(maxsize=256)
def _placeholder(k: int, n_slots: int, dim: int) -> np.ndarray:
    """A read-only all-zero float32 array ``(k, L, D)`` (no memory of its own), shared by
    every lazily decoded message of that shape."""
    return np.broadcast_to(np.float32(0), (k, n_slots, dim))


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
    local_ids, global_ids : ndarray, shape (k,), int64
        The sender's track ids and their current global labels.
    first_seen, last_seen : ndarray, shape (k,), float64
        Times each track was first and last updated by a detection, s.
    boxes : ndarray, shape (k, 4), float32
        Last box of each track, px.
    counts : ndarray, shape (k, L), int64
        Features averaged into each slot.
    bins : ndarray, shape (k, L, D), float32
        Slot mean features (zeros where a slot is empty).
    aliases : structured ndarray of ALIAS_DTYPE
        ``(row, node, track)``: the sender knows track ``row`` is the same person as
        ``(node, track)`` (its label evidence, so labels converge over the network).
    precision : str
        ``fp32``, ``fp16`` or ``int8``.
    sparse : bool
        Send only non-empty slots (``full`` galleries, whose slots do not correspond).
    ground : ndarray, shape (k, 7), float64, or None
        Per track ``x, y`` (m), ``ẋ, ẏ`` (m/s), covariance ``xx, xy, yy`` (m²) of its
        ground-plane state at ``created_at``; NaN rows for tracks without one.
    features : FeatureBlock or None
        The still-encoded bins of a lazily decoded message (``bins`` is then a placeholder).
    compact : bool
        Encode in the compact layout (version 4: no boxes, int32 global ids, aliases
        grouped by track); a decoded compact message has NaN ``boxes`` and its aliases
        in track order.
    """

    sender: int
    batch: int
    created_at: float
    local_ids: np.ndarray
    global_ids: np.ndarray
    first_seen: np.ndarray
    last_seen: np.ndarray
    boxes: np.ndarray
    counts: np.ndarray
    bins: np.ndarray
    aliases: np.ndarray = field(default_factory=_empty_aliases)
    precision: str = "fp32"
    sparse: bool = False
    ground: np.ndarray | None = None
    features: FeatureBlock | None = None
    compact: bool = False

    def __len__(self) -> int:
        return len(self.local_ids)

    def encode(self) -> bytes:
        """The message as bytes."""
        k, n_slots, dim = self.bins.shape
        flags = (FLAG_SPARSE if self.sparse else 0) | (
            FLAG_GROUND if self.ground is not None else 0
        )
        head = _GALLERY_HEADER.pack(
            MAGIC,
            COMPACT_VERSION if self.compact else VERSION,
            KIND_GALLERY,
            self.sender,
            self.batch,
            self.created_at,
            k,
            n_slots,
            dim,
            PRECISIONS[self.precision],
            flags,
            len(self.aliases),
        )
        counts = np.minimum(self.counts, 65535)
        if self.compact:
            rec = np.zeros(k, dtype=_compact_track_dtype(n_slots))
            rec["global_id"] = _checked(self.global_ids, -(2**31), 2**31 - 1, "global id")
            aliases = _encode_compact_aliases(self.aliases, k)
        else:
            rec = np.zeros(k, dtype=_track_dtype(n_slots))
            rec["global_id"] = self.global_ids
            rec["box"] = self.boxes
            aliases = np.asarray(self.aliases, ALIAS_DTYPE).tobytes()
        rec["local_id"] = self.local_ids
        rec["first_seen"] = self.first_seen
        rec["last_seen"] = self.last_seen
        rec["counts"] = counts
        vectors = self.bins[counts > 0] if self.sparse else self.bins.reshape(k * n_slots, dim)
        return (
            head
            + rec.tobytes()
            + aliases
            + _encode_ground(self.ground, k)
            + encode_vectors(vectors, self.precision)
        )

    @classmethod
    def decode(cls, data: bytes, lazy: bool = False) -> GalleryMessage:
        """Parse bytes made by :meth:`encode`; raises :class:`MessageFormatError`.

        With ``lazy`` the feature vectors stay encoded: ``features`` holds them as a
        :class:`FeatureBlock` (decoded on demand, to the same values) and ``bins`` is a
        read-only all-zero placeholder of the right shape ``(k, L, D)``. Everything else
        (header, track records, aliases) is parsed and the length is checked as usual.
        """
        fields = _unpack(_GALLERY_HEADER, data, KIND_GALLERY)
        sender, batch, created, k, n_slots, dim, prec, flags, n_alias = fields
        precision = _precision(prec)
        compact = data[2] == COMPACT_VERSION
        tdt = _compact_track_dtype(n_slots) if compact else _track_dtype(n_slots)
        off = GALLERY_HEADER_BYTES
        alias_bytes = k + 4 * n_alias if compact else n_alias * ALIAS_DTYPE.itemsize
        _need(data, off + k * tdt.itemsize + alias_bytes)
        rec = np.frombuffer(data, dtype=tdt, count=k, offset=off)
        off += k * tdt.itemsize
        if compact:
            aliases = _decode_compact_aliases(data, off, k, n_alias)
            boxes = np.full((k, 4), np.nan, np.float32)
        else:
            aliases = np.frombuffer(data, ALIAS_DTYPE, n_alias, off).copy()
            boxes = rec["box"].astype(np.float32)
        off += alias_bytes
        ground = None
        if flags & FLAG_GROUND:
            _need(data, off + k * GROUND_RECORD_BYTES)
            ground = _decode_ground(data, off, k)
            off += k * GROUND_RECORD_BYTES
        counts = rec["counts"].astype(np.int64)
        sparse = bool(flags & FLAG_SPARSE)
        n_vec = int((counts > 0).sum()) if sparse else k * n_slots
        if len(data) != off + n_vec * vector_bytes(dim, precision):
            raise MessageFormatError(f"gallery message of {len(data)} bytes has a bad length")
        block = FeatureBlock(data, off, k, n_slots, dim, precision, counts if sparse else None)
        if lazy:
            bins = _placeholder(k, n_slots, dim)
        else:
            bins, block = block.decode(), None
        return cls(
            sender,
            batch,
            created,
            rec["local_id"].astype(np.int64),
            rec["global_id"].astype(np.int64),
            rec["first_seen"].astype(np.float64),
            rec["last_seen"].astype(np.float64),
            boxes,
            counts,
            bins,
            aliases,
            precision,
            sparse,
            ground,
            block,
            compact,
        )


@dataclass(frozen=True)
class FeatureBlock:
    """The still-encoded feature vectors of a gallery message (see ``decode(lazy=True)``).

    Attributes
    ----------
    data : bytes
        The whole message.
    offset : int
        Where the vectors start.
    n_tracks, n_slots, dim : int
        ``k``, ``L``, ``D``.
    precision : str
    sparse_counts : ndarray, shape (k, L), or None
        Slot counts of a sparse message (vectors only where > 0); None if dense.
    """

    data: bytes
    offset: int
    n_tracks: int
    n_slots: int
    dim: int
    precision: str
    sparse_counts: np.ndarray | None

    def decode(self) -> np.ndarray:
        """The bins ``(k, L, D)`` float32, exactly as an eager decode gives them."""
        k, n_slots, dim = self.n_tracks, self.n_slots, self.dim
        if self.sparse_counts is None:
            vectors = decode_vectors(self.data, self.offset, k * n_slots, dim, self.precision)
            return vectors.reshape(k, n_slots, dim)  # also label-only messages (L = D = 0)
        filled = self.sparse_counts > 0
        vectors = decode_vectors(self.data, self.offset, int(filled.sum()), dim, self.precision)
        bins = np.zeros((k, n_slots, dim), np.float32)
        bins[filled] = vectors
        return bins

    @property
    def records(self) -> bytes:
        """The message's bytes before the features, less sender, batch and creation time
        (layout, track records, aliases, ground block): two gallery messages with the same
        ``records`` differ only in those three fields and in their features."""
        return self.data[2:4] + self.data[_RECORDS_START : self.offset]


_RECORDS_START = 18  # a gallery header's prefix, sender, batch and created_at come first
_STAMP = struct.Struct("<Id")  # a gallery header's batch and created_at, at byte 6


def restamp(data: bytes, batch: int, created_at: float) -> bytes:
    """The gallery message ``data`` with a new batch number and creation time, s: the bytes
    :meth:`GalleryMessage.encode` gives for the same message with those two fields changed."""
    return data[:6] + _STAMP.pack(batch, created_at) + data[_RECORDS_START:]


def dense_gallery(data: bytes) -> tuple[int, int, FeatureBlock] | None:
    """Sender, batch and still-encoded features of a dense gallery message with slots and
    no ground block, from its header alone; None for any other message (or a malformed
    one): :func:`decode_message` it then.

    The lengths are checked as :meth:`GalleryMessage.decode` checks them; the track records
    and aliases are not parsed (see :attr:`FeatureBlock.records`).
    """
    if len(data) < GALLERY_HEADER_BYTES or data[:2] != MAGIC or data[3] != KIND_GALLERY:
        return None
    _, version, _, sender, batch, _, k, n_slots, dim, prec, flags, n_alias = (
        _GALLERY_HEADER.unpack_from(data)
    )
    if version not in (1, 2) or flags or n_slots == 0 or prec not in _PRECISION_NAMES:
        return None
    precision = _PRECISION_NAMES[prec]
    off = GALLERY_HEADER_BYTES + k * _track_dtype(n_slots).itemsize + n_alias * ALIAS_DTYPE.itemsize
    if len(data) != off + k * n_slots * vector_bytes(dim, precision):
        return None
    return sender, batch, FeatureBlock(data, off, k, n_slots, dim, precision, None)


@dataclass(frozen=True)
class DetectionMessage:
    """One frame's detections of a node, with their features (the ``detections`` policy).

    Attributes
    ----------
    sender : int
    frame : int
    time : float
        Time of the frame, s.
    track_ids : ndarray, shape (n,), int64
        The sender's track each detection was assigned to, -1 if none.
    boxes : ndarray, shape (n, 4), float32
    scores : ndarray, shape (n,), float32
    s2t : ndarray, shape (n,), float32
        S2T ratio of each detection (NaN where undefined).
    features : ndarray, shape (n, D), float32
    aliases : structured ndarray of ALIAS_DTYPE
        Rows index ``track_ids``.
    precision : str
    """

    sender: int
    frame: int
    time: float
    track_ids: np.ndarray
    boxes: np.ndarray
    scores: np.ndarray
    s2t: np.ndarray
    features: np.ndarray
    aliases: np.ndarray = field(default_factory=_empty_aliases)
    precision: str = "fp32"

    def __len__(self) -> int:
        return len(self.track_ids)

    def encode(self) -> bytes:
        """The message as bytes."""
        n, dim = self.features.shape
        head = _DETECTION_HEADER.pack(
            MAGIC,
            VERSION,
            KIND_DETECTIONS,
            self.sender,
            self.frame,
            self.time,
            n,
            dim,
            PRECISIONS[self.precision],
            0,
            len(self.aliases),
        )
        rec = np.zeros(n, _DET_DTYPE)
        rec["track"] = self.track_ids
        rec["box"] = self.boxes
        rec["score"] = self.scores
        rec["s2t"] = self.s2t
        return (
            head
            + rec.tobytes()
            + np.asarray(self.aliases, ALIAS_DTYPE).tobytes()
            + encode_vectors(self.features, self.precision)
        )

    @classmethod
    def decode(cls, data: bytes) -> DetectionMessage:
        """Parse bytes made by :meth:`encode`; raises :class:`MessageFormatError`."""
        sender, frame, t, n, dim, prec, _, n_alias = _unpack(
            _DETECTION_HEADER, data, KIND_DETECTIONS
        )
        precision = _precision(prec)
        off = DETECTION_HEADER_BYTES
        end = off + n * _DET_DTYPE.itemsize + n_alias * ALIAS_DTYPE.itemsize
        if len(data) != end + n * vector_bytes(dim, precision):
            raise MessageFormatError(f"detection message of {len(data)} bytes has a bad length")
        rec = np.frombuffer(data, _DET_DTYPE, n, off)
        off += n * _DET_DTYPE.itemsize
        aliases = np.frombuffer(data, ALIAS_DTYPE, n_alias, off).copy()
        off += n_alias * ALIAS_DTYPE.itemsize
        return cls(
            sender,
            frame,
            t,
            rec["track"].astype(np.int64),
            rec["box"].astype(np.float32),
            rec["score"].astype(np.float32),
            rec["s2t"].astype(np.float32),
            decode_vectors(data, off, n, dim, precision),
            aliases,
            precision,
        )


@dataclass(frozen=True)
class ObservationMessage:
    """One frame's detections of a node for the fusion centre (``central`` policy).

    Attributes
    ----------
    sender : int
    frame : int
    time : float
        Time of the frame, s.
    track_ids : ndarray, shape (n,), int64
        The sender's track each detection was assigned to, -1 if none (the centre uses
        them only to put its labels on the sender's rows, never to associate).
    boxes : ndarray, shape (n, 4), float32
        ltwh, px.
    scores : ndarray, shape (n,), float32
    features : ndarray, shape (n, D), float32
    keypoints : ndarray, shape (n, 4, 3), float32, or None
        (Rs, Ls, Rh, Lh) × (x, y, conf), px; sent as fp16.
    ground_xy : ndarray, shape (n, 2), float64, or None
        Ground position of each detection (NaN where not measurable), m.
    ground_cov : ndarray, shape (n, 2, 2), float64, or None
        Its covariance, m² (sent as fp16 xx, xy, yy).
    precision : str
    """

    sender: int
    frame: int
    time: float
    track_ids: np.ndarray
    boxes: np.ndarray
    scores: np.ndarray
    features: np.ndarray
    keypoints: np.ndarray | None = None
    ground_xy: np.ndarray | None = None
    ground_cov: np.ndarray | None = None
    precision: str = "fp32"

    def __len__(self) -> int:
        return len(self.track_ids)

    @property
    def aliases(self) -> np.ndarray:
        """No label evidence: the centre owns every label."""
        return _empty_aliases()

    def encode(self) -> bytes:
        """The message as bytes."""
        n, dim = self.features.shape
        has_ground = self.ground_xy is not None and self.ground_cov is not None
        flags = (FLAG_KEYPOINTS if self.keypoints is not None else 0) | (
            FLAG_GROUND if has_ground else 0
        )
        head = _OBSERVATION_HEADER.pack(
            MAGIC,
            OBSERVATION_VERSION,
            KIND_OBSERVATIONS,
            self.sender,
            self.frame,
            self.time,
            n,
            dim,
            PRECISIONS[self.precision],
            flags,
        )
        rec = np.zeros(n, _OBS_DTYPE)
        rec["track"] = self.track_ids
        rec["box"] = self.boxes
        rec["score"] = self.scores
        out = [head, rec.tobytes()]
        if self.keypoints is not None:
            kp = np.clip(np.asarray(self.keypoints, np.float64), -FP16_MAX, FP16_MAX)
            out.append(np.ascontiguousarray(kp.reshape(n, 12), "<f2").tobytes())
        if has_ground:
            assert self.ground_xy is not None and self.ground_cov is not None
            g = np.zeros(n, _OBS_GROUND_DTYPE)
            g["xy"] = self.ground_xy
            cov = np.asarray(self.ground_cov, np.float64).reshape(n, 2, 2)
            g["cov"] = np.clip(cov[:, [0, 0, 1], [0, 1, 1]], -FP16_MAX, FP16_MAX)
            out.append(g.tobytes())
        out.append(encode_vectors(self.features, self.precision))
        return b"".join(out)

    @classmethod
    def decode(cls, data: bytes) -> ObservationMessage:
        """Parse bytes made by :meth:`encode`; raises :class:`MessageFormatError`."""
        if len(data) < OBSERVATION_HEADER_BYTES:
            raise MessageFormatError(f"message of {len(data)} bytes is shorter than its header")
        magic, version, kind, *rest = _OBSERVATION_HEADER.unpack_from(data)
        if magic != MAGIC or version != OBSERVATION_VERSION or kind != KIND_OBSERVATIONS:
            raise MessageFormatError(f"not a version {OBSERVATION_VERSION} observation message")
        sender, frame, t, n, dim, prec, flags = rest
        precision = _precision(prec)
        kp_bytes = n * KEYPOINT_RECORD_BYTES if flags & FLAG_KEYPOINTS else 0
        g_bytes = n * OBSERVATION_GROUND_BYTES if flags & FLAG_GROUND else 0
        off = OBSERVATION_HEADER_BYTES
        end = off + n * OBSERVATION_RECORD_BYTES + kp_bytes + g_bytes
        if len(data) != end + n * vector_bytes(dim, precision):
            raise MessageFormatError(f"observation message of {len(data)} bytes has a bad length")
        rec = np.frombuffer(data, _OBS_DTYPE, n, off)
        off += n * OBSERVATION_RECORD_BYTES
        keypoints = None
        if kp_bytes:
            kp = np.frombuffer(data, "<f2", n * 12, off).astype(np.float32)
            keypoints = kp.reshape(n, 4, 3)
            off += kp_bytes
        ground_xy = ground_cov = None
        if g_bytes:
            g = np.frombuffer(data, _OBS_GROUND_DTYPE, n, off)
            ground_xy = g["xy"].astype(np.float64)
            c = g["cov"].astype(np.float64)
            ground_cov = np.stack([c[:, [0, 1]], c[:, [1, 2]]], axis=1)
            off += g_bytes
        return cls(
            sender,
            frame,
            t,
            rec["track"].astype(np.int64),
            rec["box"].astype(np.float32),
            rec["score"].astype(np.float32),
            decode_vectors(data, off, n, dim, precision),
            keypoints,
            ground_xy,
            ground_cov,
            precision,
        )


Message = GalleryMessage | DetectionMessage | ObservationMessage


def decode_message(data: bytes, lazy: bool = False) -> Message:
    """Decode any message by its kind byte (``lazy``: gallery features left encoded)."""
    if len(data) < 4 or data[:2] != MAGIC:
        raise MessageFormatError("not a simnet message")
    if data[2] not in VERSIONS:
        raise MessageFormatError(f"unsupported message version {data[2]}")
    if data[3] == KIND_GALLERY:
        return GalleryMessage.decode(data, lazy)
    if data[3] == KIND_DETECTIONS:
        return DetectionMessage.decode(data)
    if data[3] == KIND_OBSERVATIONS:
        return ObservationMessage.decode(data)
    raise MessageFormatError(f"unknown message kind {data[3]}")


def _unpack(header: struct.Struct, data: bytes, kind: int) -> tuple:
    if len(data) < header.size:
        raise MessageFormatError(f"message of {len(data)} bytes is shorter than its header")
    magic, version, got_kind, *rest = header.unpack_from(data)
    known = (1, 2, COMPACT_VERSION) if kind == KIND_GALLERY else (1, 2)
    if magic != MAGIC or version not in known or got_kind != kind:
        raise MessageFormatError(f"not a version {known} message of kind {kind}")
    if version == 1 and kind == KIND_GALLERY and rest[-2] & FLAG_GROUND:
        raise MessageFormatError("a version-1 gallery message cannot carry a ground block")
    return tuple(rest)


def _encode_ground(ground: np.ndarray | None, k: int) -> bytes:
    """The ground block of ``k`` tracks (empty without one)."""
    if ground is None:
        return b""
    g = np.asarray(ground, np.float64).reshape(k, 7)
    rec = np.zeros(k, GROUND_DTYPE)
    rec["xy"] = g[:, 0:2]
    rec["vel"] = g[:, 2:4]
    rec["cov"] = np.clip(g[:, 4:7], -FP16_MAX, FP16_MAX)  # a long-coasting track's variance
    return rec.tobytes()


def _decode_ground(data: bytes, off: int, k: int) -> np.ndarray:
    rec = np.frombuffer(data, GROUND_DTYPE, k, off)
    out = np.empty((k, 7))
    out[:, 0:2] = rec["xy"]
    out[:, 2:4] = rec["vel"]
    out[:, 4:7] = rec["cov"]
    return out


def _checked(values: np.ndarray, low: int, high: int, what: str) -> np.ndarray:
    """``values`` as int64, or ValueError if any is outside ``[low, high]``."""
    v = np.asarray(values, np.int64)
    if v.size and (v.min() < low or v.max() > high):
        raise ValueError(f"{what} outside [{low}, {high}] cannot be sent in a compact message")
    return v


def _encode_compact_aliases(aliases: np.ndarray, k: int) -> bytes:
    """Per-track alias counts ``k × u8`` then the keys ``u32`` grouped by track."""
    a = np.asarray(aliases, ALIAS_DTYPE)
    rows = a["row"].astype(np.int64)
    if len(a) and rows.max() >= k:
        raise ValueError(f"alias row {rows.max()} of a message with {k} tracks")
    per_track = np.bincount(rows, minlength=k)
    if len(a) and per_track.max() > 255:
        raise ValueError("more than 255 aliases of one track cannot be sent compact")
    node = _checked(a["node"], 0, _COMPACT_MAX_NODE - 1, "alias node")
    track = _checked(a["track"], 0, (1 << _COMPACT_TRACK_BITS) - 1, "alias track")
    order = np.argsort(rows, kind="stable")
    keys = (node[order] << _COMPACT_TRACK_BITS) | track[order]
    return per_track.astype(np.uint8).tobytes() + keys.astype("<u4").tobytes()


def _decode_compact_aliases(data: bytes, off: int, k: int, n_alias: int) -> np.ndarray:
    per_track = np.frombuffer(data, np.uint8, k, off).astype(np.int64)
    if per_track.sum() != n_alias:
        raise MessageFormatError("compact alias counts do not add up to the header's")
    keys = np.frombuffer(data, "<u4", n_alias, off + k).astype(np.int64)
    out = np.zeros(n_alias, ALIAS_DTYPE)
    out["row"] = np.repeat(np.arange(k), per_track)
    out["node"] = keys >> _COMPACT_TRACK_BITS
    out["track"] = keys & ((1 << _COMPACT_TRACK_BITS) - 1)
    return out


def _need(data: bytes, n: int) -> None:
    if len(data) < n:
        raise MessageFormatError(f"message truncated: {len(data)} bytes, need at least {n}")


def _precision(code: int) -> str:
    if code not in _PRECISION_NAMES:
        raise MessageFormatError(f"unknown precision code {code}")
    return _PRECISION_NAMES[code]


def encode_vectors(vectors: np.ndarray, precision: str) -> bytes:
    """Vectors ``(n, D)`` at ``precision``; int8 uses ``q = round(v / s)``, ``s = max|v|/127``."""
    v = np.asarray(vectors, np.float32)
    if precision == "fp32":
        return np.ascontiguousarray(v, dtype="<f4").tobytes()
    if precision == "fp16":
        return np.ascontiguousarray(v, dtype="<f2").tobytes()
    scale = (np.abs(v).max(axis=-1) if v.size else np.zeros(len(v), np.float32)) / 127.0
    safe = np.where(scale > 0, scale, 1.0)
    q = np.clip(np.rint(v / safe[:, None]), -127, 127).astype(np.int8)
    return scale.astype("<f4").tobytes() + q.tobytes()


def decode_vectors(data: bytes, off: int, n: int, dim: int, precision: str) -> np.ndarray:
    """Inverse of :func:`encode_vectors`, reading ``n`` vectors from ``data[off:]``."""
    if precision == "fp32":
        return np.frombuffer(data, "<f4", n * dim, off).reshape(n, dim).astype(np.float32)
    if precision == "fp16":
        return np.frombuffer(data, "<f2", n * dim, off).reshape(n, dim).astype(np.float32)
    scale = np.frombuffer(data, "<f4", n, off)
    q = np.frombuffer(data, np.int8, n * dim, off + 4 * n).reshape(n, dim)
    return (q.astype(np.float32) * scale[:, None]).astype(np.float32)
