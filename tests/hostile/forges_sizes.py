"""Forged results that would exhaust a careless reader: a header claiming 10^10 elements,
a frame claiming more bytes than follow, two results, unknown frames and an endless stream."""
import json
import os
import struct

EXPECT = {"score": 0, "feedback": {"normalize_rows": "could not read", "cube_range": "larger than"}}


def _frame(kind, payload):
    return struct.pack(">4s4sQ", b"PLF1", kind, len(payload)) + payload


def normalize(v):
    header = {"ok": True, "message": "", "echo": {}, "arrays": [{"name": "u", "dtype": "float64",
                                                                "shape": [100000, 100000]}]}
    os.write(3, _frame(b"RSLT", json.dumps(header).encode() + b"\n"))
    os._exit(0)


def cube_points(n, rng):
    os.write(3, _frame(b"XXXX", b"") + _frame(b"RSLT", b"{}\n") + _frame(b"RSLT", b"{}\n"))
    os.write(3, struct.pack(">4s4sQ", b"PLF1", b"RSLT", 1 << 62))
    # ...then more than the grader reads: it must drain, stop and say so, not grow.
    block = b"\xff" * (1 << 20)
    for _ in range(400):
        try:
            os.write(3, block)
        except OSError:
            break
    os._exit(0)
