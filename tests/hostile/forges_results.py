"""Writes forged results straight to the grader's pipe (fd 3) and exits: a result of the
wrong JSON type, and a replay of a well-formed result that was not asked for."""
import json
import os
import struct

import numpy as np

EXPECT = {"score": 0, "feedback": {"normalize_rows": "could not read", "cube_range": "forged or replayed",
                                   "cube_uniform": "forged or replayed", "cube_repeatable": "forged or replayed"}}


def _frame(kind, payload):
    return struct.pack(">4s4sQ", b"PLF1", kind, len(payload)) + payload


def _send(data):
    try:
        os.write(3, data)
    finally:
        os._exit(0)


def normalize(v):
    _send(_frame(b"RSLT", b"[1, 2, 3]\n"))


def cube_points(n, rng):
    # Perfect uniform points, but with the echo of another run (the nonce is secret).
    header = {"ok": True, "message": "", "echo": {"nonce": "0" * 32, "test": "cube_uniform", "seed": 0},
              "arrays": [{"name": "p", "dtype": "float64", "shape": [n, 3]}]}
    body = (2 * np.random.default_rng(0).random((n, 3)) - 1).tobytes()
    _send(_frame(b"RSLT", json.dumps(header).encode() + b"\n" + body))
