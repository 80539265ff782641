"""Noticing a submission that hands in the reference instead of its own code.

Statistics cannot tell a student's function from the reference it is graded against, so
the grader looks at what the code *does* instead, in two ways:

- **statically**, before grading (:func:`static_findings`): the submission's Python files
  are parsed, and an import of photonlab's modules that hold a graded function's reference
  (``photonlab.stages…``, ``photonlab.render…``, ``photonlab.grading.solutions…``, or the
  ``photonlab`` package itself), by ``import``, ``importlib.import_module``,
  ``__import__`` or a module name in a string, marks that function;
- **at run time**, in the sandboxed worker (:func:`install`): a profile hook notices a call
  into the code of a graded function's reference made by the student's code (from a
  student's function, or from a frame of the student's files) -- or a student's function
  whose code *is* the reference's, copied word for word -- and a snapshot of
  photonlab's, NumPy's and the builtins' functions notices any that the student's code
  replaced (monkeypatching the grader, the reference or the random numbers).

Either gives zero for the tests of that function, with a message that says why. The
limits are stated in ``docs/instructors.md``: the reference rewritten by hand (renamed
variables, reordered lines) is not noticed, and code in the same process that sets out to
defeat the hook (with ctypes, say) can; the sandbox keeps the verdict, the expected
values and the other tests out of its reach regardless.
"""

from __future__ import annotations

import ast
import re
import sys
from pathlib import Path

from . import student

_state = {"names": {}, "labels": {}, "depth": 0, "problem": None, "root": "", "snapshot": None, "hook": None}


# ----------------------------------------------------------------------------- references

def references(names):
    """The reference object of each graded function name, from the lessons' solutions.

    Returns
    -------
    dict of str to object
    """
    from .catalog import LESSONS

    found = {}
    for lesson in LESSONS:
        wanted = [n for n in lesson.functions if n in names and n not in found]
        if not wanted:
            continue
        module = student.load_module(lesson.solution)
        for n in wanted:
            obj = getattr(module, n, None)
            if obj is not None:
                found[n] = obj
    return found


def other_references(names):
    """Other implementations of each graded name in photonlab (the registry's ``also``): the
    teaching kd-tree's search is lesson 05's reference as much as the fast one.

    Returns
    -------
    dict of str to list of object
    """
    import importlib

    from ..stages.registry import by_function

    found = {}
    for name in names:
        record = by_function(name)
        for ref in (record.also if record else ()):
            module, function = ref.split(":")
            found.setdefault(name, []).append(getattr(importlib.import_module(module), function))
    return found


def reference_module(obj):
    """The module a reference lives in; solutions defined in their own file count as solutions."""
    module = getattr(obj, "__module__", "") or ""
    return module if module.startswith("photonlab.") else "photonlab.grading.solutions"


# --------------------------------------------------------------------------------- static

#: A string that names a photonlab module (``"photonlab.stages.emission"``).
_MODULE_NAME = re.compile(r"^photonlab(\.[A-Za-z_][A-Za-z0-9_]*)*$")


def _imported_modules(tree, strings=True):
    """(module name, imported names) for every import or module-name string of a syntax tree."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(a.name, ()) for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            found.append((node.module, tuple(a.name for a in node.names)))
        elif strings and isinstance(node, ast.Constant) and isinstance(node.value, str) \
                and _MODULE_NAME.match(node.value):
            found.append((node.value, ()))
    return found


def local_imports(path, roots=()):
    """The student's own files that ``path`` imports, at any depth, with ``path`` first.

    A module imported by name is the student's when ``name.py`` (or ``name/__init__.py``)
    lies in the importing file's folder or in one of ``roots``; other files of the
    submission are not what this file runs, and are not held against it.
    """
    path = Path(path)
    found, queue = [path], [path]
    while queue:
        current = queue.pop()
        try:
            tree = ast.parse(current.read_bytes(), filename=str(current))
        except (SyntaxError, ValueError, OSError, RecursionError, MemoryError):
            continue
        for module, imported in _imported_modules(tree, strings=False):
            # ``from pkg import tools`` may import the submodule pkg/tools.py.
            for name in (module, *(f"{module}.{n}" for n in imported)):
                parts = name.split(".")
                for folder in (current.parent, *map(Path, roots)):
                    for candidate in (folder.joinpath(*parts).with_suffix(".py"),
                                      folder.joinpath(*parts, "__init__.py")):
                        if candidate.is_file() and candidate not in found:
                            found.append(candidate)
                            queue.append(candidate)
    return found


def static_findings(files, names, module_of):
    """Which graded functions the submission's files import the reference of.

    Parameters
    ----------
    files : list of Path
        The submission's Python files.
    names : iterable of str
        The graded function names.
    module_of : dict of str to str or tuple of str
        Each name's reference module (:func:`reference_module`), or several.

    Returns
    -------
    dict of str to str
        Graded name -> the student-facing reason.
    """
    findings = {}
    for path in files:
        try:
            tree = ast.parse(Path(path).read_bytes(), filename=str(path))
        except (SyntaxError, ValueError, OSError, RecursionError, MemoryError):
            continue
        for module, imported in _imported_modules(tree):
            if not (module == "photonlab" or module.startswith("photonlab.")):
                continue
            for name in names:
                refs = module_of.get(name, "")
                refs = (refs,) if isinstance(refs, str) else refs
                hit = (module.startswith("photonlab.grading.solutions")
                       or any(ref == module or ref.startswith(module + ".") for ref in refs)
                       or (imported and name in imported and module.startswith("photonlab")))
                if hit and name not in findings:
                    findings[name] = (f"{Path(path).name} imports {module}, where the reference of {name} "
                                      f"lives; graded code must be your own, so the tests of {name} score zero")
    return findings


# -------------------------------------------------------------------------------- run time

def _hook(frame, event, arg):
    # The name first (a cached string hash), then the code itself. Code objects compare by
    # their bytecode and constants, so the reference loaded anew from its file, or copied
    # into the student's file word for word, is noticed too.
    if event == "call" and frame.f_code.co_name in _state["names"]:
        code = frame.f_code
        for ref in _state["names"][code.co_name]:
            if code == ref:
                _reference_called(frame, ref)
                return


def _reference_called(frame, ref):
    name = _state["labels"][id(ref)]
    code = frame.f_code
    if code.co_filename != ref.co_filename:
        problem = (f"your {code.co_name} is the reference implementation of {name}, copied word for word; "
                   "graded code must be your own, so this test scores zero")
    else:
        by_student = _state["depth"] > 0
        root = _state["root"]
        f = frame.f_back
        for _ in range(64):
            if f is None or by_student:
                break
            by_student = bool(root) and f.f_code.co_filename.startswith(root)
            f = f.f_back
        if not by_student:
            return
        problem = (f"your code calls the reference implementation of {name}; graded code must be your own, "
                   "so this test scores zero")
    if _state["problem"] is None:
        _state["problem"] = problem


def enter():
    """A student's function starts (told by :class:`.student._Wrapped`, once installed).

    The hook watches only while the student's code runs: the grader's own code between the
    calls (the reference tracer of lesson 10, say) runs at full speed.
    """
    _state["depth"] += 1
    if _state["depth"] == 1 and _state["names"]:
        sys.setprofile(_hook)


def leave():
    """A student's function has returned and its outputs are checked."""
    if _state["depth"] == 1 and _state["names"]:
        if sys.getprofile() is not _hook and _state["problem"] is None:
            _state["problem"] = ("your code removed the grader's watch (sys.setprofile) while it was graded; "
                                 "this test scores zero")
        sys.setprofile(None)
    _state["depth"] -= 1


def current_problem():
    """What the guard has seen so far, or None (also when it is not installed)."""
    if _state["snapshot"] is not None and _state["problem"] is None:
        _state["problem"] = _compare(_state["snapshot"])
    return _state["problem"]


def _watched_modules():
    return [m for name, m in list(sys.modules.items())
            if m is not None and (name == "builtins" or name == "numpy" or name.startswith(("numpy.", "photonlab")))]


def _snapshot():
    entries = {}
    for module in _watched_modules():
        mname = getattr(module, "__name__", "?")
        for key, value in list(vars(module).items()):
            entries[(mname, key)] = id(value)
            if isinstance(value, type) and getattr(value, "__module__", "").startswith("photonlab"):
                for attr, member in list(vars(value).items()):
                    entries[(mname, f"{key}.{attr}")] = id(member)
    return entries, {id(m): m for m in _watched_modules()}


def _seal():
    """A fingerprint of the guard's own state: the student's code could clear it in place."""
    return (id(_state["names"]), sum(len(v) for v in _state["names"].values()), len(_state["labels"]),
            tuple(sorted(_state["labels"])))


def _compare(snapshot):
    entries, _ = snapshot
    changed = []
    if _state.get("seal") != _seal():
        changed.append("the grader's watch (photonlab.grading.guard)")
    current = {}
    for module in _watched_modules():
        current[getattr(module, "__name__", "?")] = module
    for (mname, key), ident in entries.items():
        module = current.get(mname)
        if module is None:
            continue
        owner, _, attr = key.partition(".")
        try:
            value = vars(module)[owner]
            if attr:
                value = vars(value)[attr]
        except (KeyError, TypeError):
            changed.append(f"{mname}.{key}")
            continue
        if id(value) != ident:
            changed.append(f"{mname}.{key}")
    if not changed:
        return None
    shown = ", ".join(changed[:3]) + (f" and {len(changed) - 3} more" if len(changed) > 3 else "")
    return (f"your code replaced {shown} while it was graded; graded code must not change photonlab, NumPy "
            "or Python's builtins, so this test scores zero")


class Watch:
    """What :func:`install` returns: checks after the import and after the collect step."""

    def after_import(self):
        return current_problem()

    def finish(self):
        return current_problem()


def install(uses, student_root=""):
    """Start watching, in the worker, before the student's file is imported.

    Parameters
    ----------
    uses : iterable of str
        The graded functions of this test.
    student_root : str
        Folder of the student's files: a call to the reference from a frame of a file
        there counts as the student's.
    """
    import importlib
    import inspect
    import threading

    # Everything the collect step relies on, imported now so that the snapshot covers it:
    # NumPy loads numpy.random lazily, and the student's code could import a module first
    # and replace its functions before anything else has touched it.
    for name in ("numpy", "numpy.random", "numpy.linalg", "numpy.fft", "photonlab.stats",
                 "photonlab.grading.checks", "photonlab.grading.framework", "photonlab.grading.channel",
                 "photonlab.grading.student", "photonlab.grading.worker", "photonlab.pipeline"):
        importlib.import_module(name)

    refs = references(set(uses))
    others = other_references(set(uses))
    names, labels = {}, {}
    for name, obj in [*refs.items(), *((n, o) for n, objs in others.items() for o in objs)]:
        code = getattr(inspect.unwrap(obj), "__code__", None)
        if code is not None:
            names.setdefault(code.co_name, []).append(code)
            labels[id(code)] = f"{name} ({reference_module(obj)}.{name})"
    _state.update(names=names, labels=labels, depth=0, problem=None, root=student_root, hook=_hook)
    student.WATCH = sys.modules[__name__]      # student's calls now tell enter() and leave()
    _state["seal"] = _seal()
    _state["snapshot"] = _snapshot()
    if names:
        threading.setprofile(_hook)   # threads the student starts are watched all their life
    return Watch()
