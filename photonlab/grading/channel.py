"""What crosses from the sandboxed child back to the grader: framed messages on a pipe.

The child writes *frames* to an inherited pipe; the grader reads them with hard caps and
parses them without ever trusting them. A frame is::

    b"PLF1" | kind (4 bytes) | length (8 bytes, big-endian) | payload

with kinds

- ``IMPT``: the student's file has been imported (JSON payload: the callables it
  defines, the import time). The test's time limit starts here, so a slow import is
  measured once, by its own limit.
- ``RSLT``: the outcome. The payload is a JSON header of at most :data:`MAX_HEADER`
  bytes, a newline, then the raw bytes of each array in the header's order. The header is
  ``{"ok": bool, "message": str, "echo": {...}, "arrays": [{"name", "dtype", "shape"}]}``.

No pickles, no zip archives and no file system: the sizes are known from the header
before any byte is allocated, the dtypes come from an allow-list, and everything that does
not parse becomes a :class:`ChannelError` with a message the student can read. The child
runs the student's code, so it can write anything here; the grader only ever gets plain
arrays out of it, and judges them itself.
"""

from __future__ import annotations

import json
import os
import struct

import numpy as np

MAGIC = b"PLF1"
#: Largest JSON header the grader accepts, in bytes.
MAX_HEADER = 1 << 20
#: Largest total of array bytes the grader accepts from one test, in bytes.
MAX_ARRAY_BYTES = 512 << 20
#: The dtypes an output array may have: booleans, integers and floats, native order.
DTYPES = ("bool", "int8", "int16", "int32", "int64", "uint8", "uint16", "uint32", "uint64",
          "float16", "float32", "float64")
_PREFIX = struct.Struct(">4s4sQ")


class ChannelError(Exception):
    """What the child sent cannot be read; the message says what was wrong with it."""


def frame(kind, payload):
    """One frame: magic, kind, length and payload, as bytes."""
    return _PREFIX.pack(MAGIC, kind, len(payload)) + payload


def write_frame(fd, kind, payload):
    """Write one frame to the file descriptor ``fd`` (all of it, or raise OSError)."""
    data = memoryview(frame(kind, payload))
    while data:
        n = os.write(fd, data)
        data = data[n:]


def encode_result(ok, message="", arrays=None, echo=None):
    """The payload of an ``RSLT`` frame.

    Parameters
    ----------
    ok : bool
    message : str
    arrays : dict of str to ndarray, optional
        Numeric or boolean arrays (any other dtype raises TypeError).
    echo : dict, optional
        JSON-able values the grader sent and wants back (the test, the seed, a nonce).
    """
    arrays = arrays or {}
    entries, blobs = [], []
    for name, value in arrays.items():
        arr = np.asarray(value)
        if not arr.flags.c_contiguous:
            arr = arr.copy(order="C")    # (np.ascontiguousarray would make a 0-d array 1-d)
        if arr.dtype.byteorder == ">":
            arr = arr.astype(arr.dtype.newbyteorder("="))
        if arr.dtype.name not in DTYPES:
            raise TypeError(f"output {name!r} has dtype {arr.dtype}, not a numeric or boolean array")
        entries.append({"name": str(name), "dtype": arr.dtype.name, "shape": list(arr.shape)})
        blobs.append(arr.tobytes())
    header = json.dumps({"ok": bool(ok), "message": str(message), "echo": echo or {},
                         "arrays": entries}).encode()
    return header + b"\n" + b"".join(blobs)


def add_to_echo(payload, values):
    """The ``RSLT`` payload with ``values`` added to its echo (the arrays untouched)."""
    cut = payload.index(b"\n")
    header = json.loads(payload[:cut])
    header["echo"].update(values)
    return json.dumps(header).encode() + payload[cut:]


def split_frames(data):
    """The frames in ``data`` as a list of (kind, payload); raise ChannelError if malformed."""
    frames, pos = [], 0
    while pos < len(data):
        if len(data) - pos < _PREFIX.size:
            raise ChannelError("the child's output ends in the middle of a frame")
        magic, kind, length = _PREFIX.unpack_from(data, pos)
        pos += _PREFIX.size
        if magic != MAGIC:
            raise ChannelError("the child's output is not in the grader's format (bad magic)")
        if length > len(data) - pos:
            raise ChannelError(f"a frame claims {length} bytes but only {len(data) - pos} follow")
        frames.append((kind, bytes(data[pos:pos + length])))
        pos += length
    return frames


def decode_json(payload, what):
    """A JSON object from bytes, or ChannelError."""
    if len(payload) > MAX_HEADER:
        raise ChannelError(f"the {what} is {len(payload)} bytes, more than the limit of {MAX_HEADER}")
    try:
        value = json.loads(payload.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise ChannelError(f"the {what} is not valid JSON ({type(exc).__name__})") from None
    if not isinstance(value, dict):
        raise ChannelError(f"the {what} is a JSON {type(value).__name__}, not an object")
    return value


def decode_result(payload, max_bytes=MAX_ARRAY_BYTES):
    """The status dict and the arrays of an ``RSLT`` payload.

    Returns
    -------
    status : dict
        ``ok`` (bool), ``message`` (str) and ``echo`` (dict), type-checked.
    arrays : dict of str to ndarray
        Read-only views into ``payload``, each checked against the header.

    Raises
    ------
    ChannelError
        If anything is missing, of the wrong type, too large or inconsistent.
    """
    cut = payload.find(b"\n", 0, MAX_HEADER + 1)
    if cut < 0:
        raise ChannelError("the result has no header within the first MB")
    header = decode_json(payload[:cut], "result header")
    ok, message, echo, entries = (header.get(k) for k in ("ok", "message", "echo", "arrays"))
    if not isinstance(ok, bool) or not isinstance(message, str) or not isinstance(echo, dict) \
            or not isinstance(entries, list):
        raise ChannelError("the result header has fields of the wrong type")
    body = memoryview(payload)[cut + 1:]
    arrays, pos, total = {}, 0, 0
    for entry in entries:
        if not isinstance(entry, dict):
            raise ChannelError("an array entry of the result header is not an object")
        name, dtype, shape = entry.get("name"), entry.get("dtype"), entry.get("shape")
        if not isinstance(name, str) or name in arrays or len(name) > 200:
            raise ChannelError("an array of the result has a missing, repeated or overlong name")
        if dtype not in DTYPES:
            raise ChannelError(f"array {name!r} has dtype {dtype!r}, which the grader does not accept")
        if not isinstance(shape, list) or len(shape) > 8 or not all(
                type(s) is int and 0 <= s <= max_bytes for s in shape):
            raise ChannelError(f"array {name!r} has an invalid shape {shape!r}")
        size = int(np.prod(shape, dtype=object)) * np.dtype(dtype).itemsize
        total += size
        if total > max_bytes:
            raise ChannelError(f"the outputs add up to more than {max_bytes >> 20} MB")
        if pos + size > len(body):
            raise ChannelError(f"array {name!r} is cut short")
        arr = np.frombuffer(body[pos:pos + size], dtype=dtype).reshape(shape)
        arrays[name] = arr
        pos += size
    if pos != len(body):
        raise ChannelError(f"{len(body) - pos} bytes follow the last array of the result")
    return {"ok": ok, "message": message[:4000], "echo": echo}, arrays
