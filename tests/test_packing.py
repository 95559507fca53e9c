"""The pieces of a command's msgpack against umsgpack's packing of the same command whole."""

from __future__ import annotations

import numpy as np
import umsgpack
from hypothesis import given, settings
from hypothesis import strategies as st

from prrr_pin.app.packing import Float32Buffer, packb, pieces


def as_umsgpack(value: object) -> object:
    """``value`` with each Float32Buffer as the Ext it stands for, for umsgpack to pack."""
    if isinstance(value, dict):
        return {k: as_umsgpack(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [as_umsgpack(v) for v in value]
    if isinstance(value, Float32Buffer):
        return umsgpack.Ext(0x17, np.asarray(value.values, np.float32).tobytes())
    return value


#: float32 arrays of the lengths where msgpack changes an extension's header: the fixext
#: payloads (4, 8, 16 bytes), ext 8, ext 16 and ext 32
buffers = st.sampled_from([1, 2, 4, 5, 63, 64, 16383, 16384, 20000]).map(
    lambda n: Float32Buffer(np.linspace(-1.0, 1.0, n)))
leaves = (st.none() | st.booleans() | st.integers(-2**40, 2**40) | st.floats()
          | st.text(max_size=40) | st.binary(max_size=300) | buffers)


def containers(children):
    return (st.lists(children, max_size=20)
            | st.dictionaries(st.text(max_size=8), children, max_size=20))


@settings(max_examples=150, deadline=None)
@given(st.recursive(leaves, containers, max_leaves=40))
def test_pieces_join_to_umsgpacks_bytes(value: object) -> None:
    assert b"".join(pieces(value)) == umsgpack.packb(as_umsgpack(value))


def test_large_maps_and_arrays_take_their_long_headers() -> None:
    """Past 15 and 65535 entries msgpack takes 16- and 32-bit headers."""
    for n in (15, 16, 65535, 65536):
        value = {"keys": {str(k): k for k in range(n)}, "items": list(range(n))}
        assert packb(value) == umsgpack.packb(value)


def test_a_track_is_packed_from_a_strided_view_without_changing_it() -> None:
    """A pose track's position columns (a view with a row stride) pack as their float32
    values in C order."""
    poses = np.arange(30, dtype=np.float32).reshape(5, 6)
    packed = umsgpack.unpackb(packb({"values": Float32Buffer(poses[:, :3])}))
    assert packed["values"].type == 0x17
    np.testing.assert_array_equal(np.frombuffer(packed["values"].data, np.float32),
                                  poses[:, :3].ravel())
