"""The child process that runs the student's code for one graded test.

``python -m photonlab.grading.worker REQUEST.json`` reads what to do from the request,
imports the student's file fresh, runs the test's ``collect`` step and writes

- the arrays it returned to ``request["outputs"]`` (``.npz``, no pickles), and
- ``{"ok": bool, "message": str}`` to ``request["status"]`` (JSON).

Nothing else crosses back to the grader, so the student's code -- whatever it does to the
modules it can reach -- cannot change the expected values, which the grader's own process
computes. A memory and a file-size limit keep a runaway student from taking the machine
down; the grader enforces the time limit by killing this process.

With ``"mode": "probe"`` the worker only imports the file and reports which of the
requested functions it defines, so that a file that does not import (or hangs on import)
is found once instead of once per test.
"""

from __future__ import annotations

import json
import sys


def _limit_resources(memory_mb):
    try:
        import resource
    except ImportError:   # not on Windows
        return
    for limit, value in ((getattr(resource, "RLIMIT_AS", None), memory_mb * 2**20),
                         (getattr(resource, "RLIMIT_FSIZE", None), 64 * 2**20)):
        if limit is None or not value:
            continue
        try:
            soft, hard = resource.getrlimit(limit)
            if hard != resource.RLIM_INFINITY:
                value = min(value, hard)
            resource.setrlimit(limit, (value, hard))
        except (ValueError, OSError):
            pass


def _load_suite(source):
    from .runner import load_suite

    return load_suite(source)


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


def run(request):
    """Do what the request says; return the status dict (and write the outputs file)."""
    from ..errors import StageError
    from .student import Student, StudentError, load_module

    try:
        if request["mode"] == "probe":
            import inspect

            module = load_module(request["file"])
            defined = [k for k, v in vars(module).items() if inspect.isfunction(v) and not k.startswith("_")]
            return {"ok": True, "defined": defined}
        suite = _load_suite(request["suite"])
        test = suite.get(request["test"])
        student = Student(request["file"], test.uses)
        outputs = _plain(test.collect(student, int(request["seed"])))
        import numpy as np

        with open(request["outputs"], "wb") as f:
            np.savez(f, **outputs)
        return {"ok": True}
    except (StageError, StudentError) as exc:
        return {"ok": False, "message": str(exc)}
    except MemoryError:
        return {"ok": False, "message": f"ran out of memory (the limit is {request.get('memory_mb')} MB)"}
    except RecursionError:
        return {"ok": False, "message": "recursed too deeply (RecursionError)"}
    except BaseException as exc:  # noqa: BLE001 - student code may raise anything, even SystemExit
        if isinstance(exc, KeyboardInterrupt):
            raise
        from .student import where

        return {"ok": False, "message": f"grading stopped with {type(exc).__name__}: {exc}"
                                        f"{where(exc, request['file'])}"}


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    with open(argv[0]) as f:
        request = json.load(f)
    _limit_resources(int(request.get("memory_mb", 0)))
    status = run(request)
    with open(request["status"], "w") as f:
        json.dump(status, f)
    # Skip interpreter teardown: a student's atexit hook or thread must not hang the child.
    sys.stdout.flush()
    sys.stderr.flush()
    import os

    os._exit(0)


if __name__ == "__main__":
    main()
