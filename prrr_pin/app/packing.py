"""meshcat's commands as msgpack, piece by piece: a lowered command (dicts, lists and what
``umsgpack`` packs) whose large arrays are :class:`Float32Buffer` comes out as the bytes
``umsgpack.packb`` gives it, the arrays' floats written from where they lie, never copied
into one buffer of the whole command (a long run's animation is tens of MB)."""

from __future__ import annotations

import struct
from collections.abc import Iterator
from typing import Any

import numpy as np
import umsgpack

#: the msgpack extension type of a float32 array: the page's decoder reads a Float32Array
FLOAT32_EXT = 0x17

#: msgpack's fixed-length extension markers, by payload length
_FIXEXT = {1: 0xD4, 2: 0xD5, 4: 0xD6, 8: 0xD7, 16: 0xD8}


class Float32Buffer:
    """An array packed as msgpack extension 0x17 of its float32 values, in C order; made when
    packed (a view of a track, or ``np.arange`` times, costs nothing until then)."""

    def __init__(self, values: np.ndarray):
        self.values = values

    def data(self) -> memoryview:
        return memoryview(np.ascontiguousarray(self.values, np.float32)).cast("B")


def _header(small: int, marker16: int, n: int) -> bytes:
    """A map's or array's header (msgpack spec): fix form below 16 entries, else 16 or 32 bit."""
    if n < 16:
        return bytes([small | n])
    if n < 1 << 16:
        return struct.pack(">BH", marker16, n)
    return struct.pack(">BI", marker16 + 1, n)


def _ext_header(length: int, ext_type: int) -> bytes:
    """An extension's header (msgpack spec) for a payload of ``length`` bytes."""
    if length in _FIXEXT:
        return struct.pack(">Bb", _FIXEXT[length], ext_type)
    if length < 1 << 8:
        return struct.pack(">BBb", 0xC7, length, ext_type)
    if length < 1 << 16:
        return struct.pack(">BHb", 0xC8, length, ext_type)
    return struct.pack(">BIb", 0xC9, length, ext_type)


def pieces(value: Any) -> Iterator[bytes | memoryview]:
    """The msgpack of ``value`` in pieces, together ``umsgpack.packb(value)`` with each
    :class:`Float32Buffer` as ``umsgpack.Ext(FLOAT32_EXT, its float32 bytes)``."""
    if isinstance(value, dict):
        yield _header(0x80, 0xDE, len(value))
        for key, item in value.items():
            yield from pieces(key)
            yield from pieces(item)
    elif isinstance(value, list | tuple):
        yield _header(0x90, 0xDC, len(value))
        for item in value:
            yield from pieces(item)
    elif isinstance(value, Float32Buffer):
        data = value.data()
        yield _ext_header(len(data), FLOAT32_EXT)
        yield data
    else:
        yield umsgpack.packb(value)


def packb(value: Any) -> bytes:
    """The msgpack of ``value`` in one piece (what a meshcat server is sent)."""
    return b"".join(pieces(value))
