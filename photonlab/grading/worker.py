"""The process that runs the student's code for one graded test, inside the sandbox.

Started by the grader (:mod:`.runner`) through :mod:`.sandbox`, it reads its request, a
JSON object, from standard input: what to do (``"probe"`` or ``"collect"``), the
student's file, the suite and test, the seed and a nonce. It then

1. installs the :mod:`.guard` (which notices calls to the reference of a graded function,
   and changes to photonlab's or NumPy's functions),
2. imports the student's file and sends an ``IMPT`` frame (the callables it defines, the
   import's time): the grader starts the test's time limit only then,
3. runs the test's ``collect`` step and sends an ``RSLT`` frame with its arrays, the
   nonce and what the guard saw (:mod:`.channel`).

Nothing else crosses back: the expected values and the verdict are computed in the
grader's process.
"""

from __future__ import annotations

import json
import os
import sys
import time

#: File descriptor of the result pipe (set up by the sandbox).
RESULT_FD = 3


def _plain(outputs):
    """The collect step's dict as plain numeric/boolean arrays (else a clear error)."""
    import numpy as np

    if not isinstance(outputs, dict):
        raise TypeError(f"the test's collect step returned {type(outputs).__name__}, not a dict")
    plain = {}
    for key, value in outputs.items():
        arr = np.asarray(value)
        if arr.dtype.kind not in "biuf":
            raise TypeError(f"output {key!r} has dtype {arr.dtype}, not a numeric or boolean array")
        plain[str(key)] = arr
    return plain


def load_suite_from(spec):
    """The suite a request names: ``{"module": name}`` or ``{"source": text, "name": ...}``."""
    if "module" in spec:
        import importlib

        suite = importlib.import_module(spec["module"]).SUITE
    else:
        # An instructor's hidden suite: its text comes in the request, never as a file the
        # student's code could list or read.
        import types

        module = types.ModuleType(spec["name"])
        module.__file__ = f"<hidden suite {spec['name']}>"
        sys.modules[spec["name"]] = module
        exec(compile(spec["source"], module.__file__, "exec"), module.__dict__)  # noqa: S102
        suite = module.SUITE
    return suite


def run(request, send):
    """Do what the request says; ``send(kind, payload)`` writes frames. Returns the result payload."""
    from . import channel, guard
    from ..errors import StageError
    from .student import Student, StudentError, callables, load_module, where

    echo = {"nonce": request.get("nonce"), "test": request.get("test"), "seed": request.get("seed")}
    path = request["file"]
    try:
        # The suite first, so that the guard's snapshot covers it too.
        suite = load_suite_from(request["suite"]) if request["mode"] == "collect" else None
        watch = guard.install(request.get("uses", ()), student_root=request.get("student_root", ""))
        t0 = time.perf_counter()
        module = load_module(path)
        seconds = time.perf_counter() - t0
        watch.after_import()
        send(b"IMPT", json.dumps({"defined": callables(module), "seconds": seconds}).encode())
        if request["mode"] == "probe":
            return channel.encode_result(True, "", echo=echo)
        test = suite.get(request["test"])
        student = Student(path, test.uses, module=module)
        outputs = _plain(test.collect(student, int(request["seed"])))
        problem = watch.finish()
        if problem:
            return channel.encode_result(False, problem, echo=dict(echo, guard=True))
        return channel.encode_result(True, "", outputs, echo=echo)
    except (StageError, StudentError) as exc:
        problem = guard.current_problem()
        return channel.encode_result(False, problem or str(exc), echo=dict(echo, guard=bool(problem)))
    except MemoryError:
        return channel.encode_result(False, f"ran out of memory (the limit is {request.get('memory_mb')} MB)",
                                     echo=echo)
    except RecursionError:
        return channel.encode_result(False, "recursed too deeply (RecursionError)", echo=echo)
    except BaseException as exc:  # noqa: BLE001 - student code may raise anything, even SystemExit
        if isinstance(exc, KeyboardInterrupt):
            raise
        problem = guard.current_problem()
        if problem:
            return channel.encode_result(False, problem, echo=dict(echo, guard=True))
        return channel.encode_result(False, f"grading stopped with {type(exc).__name__}: {exc}"
                                            f"{where(exc, path)}", echo=echo)


def main():
    from . import channel

    request = json.loads(sys.stdin.buffer.read(1 << 24))
    os.close(0)

    def send(kind, payload):
        channel.write_frame(RESULT_FD, kind, payload)

    payload = run(request, send)
    sys.stdout.flush()
    sys.stderr.flush()
    send(b"RSLT", payload)
    # Skip interpreter teardown: a student's atexit hook or thread must not hang the child.
    os._exit(0)


if __name__ == "__main__":
    main()
