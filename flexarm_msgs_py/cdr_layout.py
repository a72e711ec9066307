"""Fixed byte layouts of the cascade's JointState messages: encode and decode by offsets.

A stream's JointState keeps its frame_id, its names and its array lengths from sample to
sample; only the stamp and the float values change. Given those, every byte offset of the
CDR form is fixed (alignment depends on position only), so a :class:`JointStateLayout`,
built once, encodes a sample by joining constant chunks with the stamp and the arrays'
bytes, and decodes one by checking the constant parts and reading the arrays where they
are. The padding bytes are not compared: some writers (Fast CDR) leave garbage there.
:mod:`flexarm_msgs_py.cdr` keeps the layouts it has seen and falls back to its field-by-field
reader for anything else, which also learns the layout of what it read.
"""
from __future__ import annotations

import struct
from collections.abc import Sequence

import numpy as np

NS_PER_S = 1_000_000_000
CDR_LE = b'\x00\x01\x00\x00'
U32 = struct.Struct('<I')
STAMP = struct.Struct('<iI')
F64 = np.dtype('<f8')
HEADER = 4          # the encapsulation header; CDR alignment counts from the byte after it


class JointStateLayout:
    """The CDR layout of a JointState with `frame_id`, `names` and arrays of `lengths`
    (position, velocity, effort). `size` is the encoded length."""

    __slots__ = ('frame_id', 'names', 'lengths', 'size', 'checks', 'arrays', 'chunks')

    def __init__(self, frame_id: str, names: Sequence[str], lengths: Sequence[int]) -> None:
        self.frame_id, self.names = frame_id, tuple(names)
        self.lengths = tuple(int(n) for n in lengths)
        checks = [(0, CDR_LE)]                   # (offset in the data, bytes it must hold)
        body = bytearray(8)                      # after the header; the stamp is bytes 0..8

        def align(n: int) -> None:
            body.extend(b'\0' * (-len(body) % n))

        def put(b: bytes) -> None:
            checks.append((HEADER + len(body), b))
            body.extend(b)

        def string(s: str) -> None:
            align(4)
            b = s.encode('utf-8')
            put(U32.pack(len(b) + 1) + b + b'\0')

        string(frame_id)
        align(4)
        put(U32.pack(len(self.names)))
        for name in self.names:
            string(name)
        arrays = []
        for n in self.lengths:
            align(4)
            put(U32.pack(n))
            if n:
                align(8)
                arrays.append(HEADER + len(body))
                body.extend(bytes(8 * n))
            else:
                arrays.append(None)
        self.size = HEADER + len(body)
        self.checks = tuple(checks)
        self.arrays = tuple(arrays)
        # constant chunks between the stamp and the arrays (CDR_LE + stamp come first)
        chunks, start = [], HEADER + 8
        for off, n in zip(arrays, self.lengths):
            if off is not None:
                chunks.append(bytes(body[start - HEADER:off - HEADER]))
                start = off + 8 * n
        chunks.append(bytes(body[start - HEADER:]))
        self.chunks = tuple(chunks)

    def encode(self, stamp_ns: int, arrays: Sequence[np.ndarray]) -> bytes:
        """CDR bytes of a sample; `arrays` are float64 contiguous of `lengths`."""
        ns = int(stamp_ns)
        parts = [CDR_LE, STAMP.pack(ns // NS_PER_S, ns % NS_PER_S)]
        chunks = iter(self.chunks)
        for arr, n in zip(arrays, self.lengths):
            if n:
                parts.append(next(chunks))
                parts.append(arr.tobytes())
        parts.append(next(chunks))
        return b''.join(parts)

    def matches(self, data: bytes) -> bool:
        """True when `data` carries this layout's constant parts at their offsets."""
        if len(data) < self.size:
            return False
        for off, b in self.checks:
            if not data.startswith(b, off):
                return False
        return True

    def read(self, data: bytes) -> tuple[int, int, list[np.ndarray]]:
        """(sec, nanosec, [position, velocity, effort]) of data that `matches`; the arrays
        are copies."""
        sec, nanosec = STAMP.unpack_from(data, HEADER)
        out = []
        for off, n in zip(self.arrays, self.lengths):
            out.append(np.frombuffer(data, F64, n, off).copy() if n else np.empty(0))
        return sec, nanosec, out


class ImuLayout:
    """The CDR layout of the contract's Imu (convert.make_imu) with header `frame_id`: only
    the frame's string moves the float block. Decoding reads linear acceleration and its
    covariance; encoding writes orientation and angular velocity as unknown."""

    __slots__ = ('frame_id', 'size', 'checks', 'accel', 'prefix')
    # orientation, its covariance, angular velocity, its covariance
    FLOATS_BEFORE_ACCEL = 4 + 9 + 3 + 9

    def __init__(self, frame_id: str, unknown: bytes = b'') -> None:
        self.frame_id = frame_id
        b = frame_id.encode('utf-8')
        frame = U32.pack(len(b) + 1) + b + b'\0'
        self.checks = ((0, CDR_LE), (HEADER + 8, frame))
        body = 8 + len(frame)
        pad = -body % 8
        self.accel = HEADER + body + pad + 8 * self.FLOATS_BEFORE_ACCEL
        self.size = self.accel + 8 * (3 + 9)
        self.prefix = frame + b'\0' * pad + unknown     # what follows the stamp, when encoding

    def matches(self, data: bytes) -> bool:
        return len(data) >= self.size and all(data.startswith(b, off) for off, b in self.checks)

    def read(self, data: bytes) -> tuple[int, int, np.ndarray, np.ndarray]:
        """(sec, nanosec, linear acceleration, its covariance) of data that `matches`."""
        sec, nanosec = STAMP.unpack_from(data, HEADER)
        return (sec, nanosec, np.frombuffer(data, F64, 3, self.accel),
                np.frombuffer(data, F64, 9, self.accel + 24).copy())

    def encode(self, stamp_ns: int, accel: np.ndarray, covariance: bytes) -> bytes:
        ns = int(stamp_ns)
        return b''.join((CDR_LE, STAMP.pack(ns // NS_PER_S, ns % NS_PER_S), self.prefix,
                         accel.tobytes(), covariance))


class LayoutCache:
    """Layouts by key (for encoding) and by data length (for decoding), bounded."""

    def __init__(self, build, limit: int = 64) -> None:
        self.build, self.limit = build, limit
        self.by_key: dict = {}
        self.by_size: dict[int, list] = {}

    def get(self, *key):
        layout = self.by_key.get(key)
        if layout is None:
            if len(self.by_key) >= self.limit:
                self.by_key.clear()
            layout = self.by_key[key] = self.build(*key)
        return layout

    def find(self, data: bytes):
        """The known layout `data` matches, or None."""
        for layout in self.by_size.get(len(data), ()):
            if layout.matches(data):
                return layout
        return None

    def learn(self, data: bytes, *key) -> None:
        """Remember the layout of `key` for data of this length, if `data` matches it (a
        writer with unusual strings, e.g. an empty one as length 0, stays on the slow path)."""
        layout = self.get(*key)
        if not layout.matches(data):
            return
        if len(self.by_size) >= self.limit:
            self.by_size.clear()
        same = self.by_size.setdefault(len(data), [])
        if layout not in same:
            same.append(layout)
