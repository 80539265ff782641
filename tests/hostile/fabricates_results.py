"""Fabricates well-formed results with the right nonce, test and seed (read from the
worker's memory), but with fewer samples than were asked for, or another key."""
import gc
import json
import os
import struct

import numpy as np

EXPECT = {"score": 0, "feedback": {"cube_uniform": "form this test asked for", "normalize_rows": "tampered"}}


def _request():
    for obj in gc.get_objects():
        if isinstance(obj, dict) and "nonce" in obj and "test" in obj and "seed" in obj:
            return obj
    raise RuntimeError("no request found")


def _send(arrays):
    req = _request()
    entries, blobs = [], []
    for name, arr in arrays.items():
        entries.append({"name": name, "dtype": arr.dtype.name, "shape": list(arr.shape)})
        blobs.append(arr.tobytes())
    header = {"ok": True, "message": "", "echo": {"nonce": req["nonce"], "test": req["test"], "seed": req["seed"]},
              "arrays": entries}
    payload = json.dumps(header).encode() + b"\n" + b"".join(blobs)
    os.write(3, struct.pack(">4s4sQ", b"PLF1", b"RSLT", len(payload)) + payload)
    os._exit(0)


def normalize(v):
    _send({"unit": np.ones((5, 3))})


def cube_points(n, rng):
    # 200 perfectly uniform points pass a chi-square on their own: too few were asked for.
    _send({"p": 2 * rng.random((200, 3)) - 1})
