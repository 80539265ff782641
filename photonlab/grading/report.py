"""What the grader shows: the terminal report of ``check``, the table of ``grade``, and
Gradescope's ``results.json``.

Gradescope's schema (the fields written here)::

    {"score": 12.0, "execution_time": 9.1, "output": "...",
     "visibility": "visible", "stdout_visibility": "hidden", "extra_data": {"seed": ..., ...},
     "tests": [{"name": "...", "number": "1.2", "score": 2.0, "max_score": 2.0,
                "status": "passed" | "failed", "output": "...", "visibility": "visible"}]}
"""

from __future__ import annotations

import textwrap


def _wrap(text, indent, width=100):
    lines = []
    for para in str(text).splitlines() or [""]:
        lines += textwrap.wrap(para, width - len(indent), break_long_words=False, break_on_hyphens=False) or [""]
    return "\n".join(indent + line for line in lines)


def _points(x):
    return f"{x:g}"


def format_check(result, verbose=False):
    """The report of ``photonlab check``: each test, its points and its feedback.

    Parameters
    ----------
    result : photonlab.grading.runner.LessonResult
    verbose : bool
        Show the confirmation of passed tests too (p-values and the like).
    """
    out = [f"{result.lesson}: grading {result.path}", ""]
    for o in result.outcomes:
        mark = "PASS" if o.passed else "FAIL"
        out.append(f"  {mark}  {_points(o.score):>3}/{_points(o.points):<3} {o.title}")
        if not o.passed or verbose:
            out.append(_wrap(o.feedback, " " * 16))
            if o.warnings and not o.passed:
                out.append(_wrap("warnings from your code: " + "; ".join(o.warnings), " " * 16))
            if o.printed and not o.passed:
                out.append(_wrap("your code printed: " + o.printed[-400:], " " * 16))
    out.append("")
    n_pass = sum(o.passed for o in result.outcomes)
    out.append(f"  {n_pass} of {len(result.outcomes)} tests passed, {_points(result.score)}/"
               f"{_points(result.max_score)} points ({result.elapsed:.1f} s)")
    if result.skipped_hidden:
        out.append(f"  {result.skipped_hidden} hidden test(s) are run only when the lesson is graded")
    return "\n".join(out)


def format_table(results):
    """The plain table that ``photonlab grade`` prints: lesson, test, score, status."""
    rows = []
    for r in results:
        if not r.outcomes and r.note:
            rows.append((r.lesson, r.note, "", ""))
        for o in r.outcomes:
            title = o.title + ("  [hidden]" if o.visibility != "visible" else "")
            rows.append((r.lesson, title, f"{_points(o.score)}/{_points(o.points)}", "passed" if o.passed else "FAILED"))
    w0 = max([len("lesson")] + [len(r[0]) for r in rows])
    w1 = min(70, max([len("test")] + [len(r[1]) for r in rows]))
    w2 = max([len("score")] + [len(r[2]) for r in rows])
    lines = [f"{'lesson':<{w0}}  {'test':<{w1}}  {'score':>{w2}}  status", "-" * (w0 + w1 + w2 + 14)]
    for a, b, c, d in rows:
        b = b if len(b) <= w1 else b[: w1 - 3] + "..."
        lines.append(f"{a:<{w0}}  {b:<{w1}}  {c:>{w2}}  {d}")
    total = sum(r.score for r in results)
    max_total = sum(r.max_score for r in results)
    lines.append("-" * (w0 + w1 + w2 + 14))
    lines.append(f"{'total':<{w0}}  {'':<{w1}}  {_points(total) + '/' + _points(max_total):>{w2}}")
    return "\n".join(lines)


def gradescope(results, elapsed=0.0, output="", extra_data=None):
    """Gradescope's ``results.json`` as a dict (exactly its schema: ``tests/data/gradescope_results.schema.json``).

    Parameters
    ----------
    results : list of photonlab.grading.runner.LessonResult
    elapsed : float
        Seconds the grading took.
    output : str
        Text shown above the tests.
    extra_data : dict, optional
        Kept by Gradescope, not shown: the seed (to regrade exactly), the grader's checksum.
    """
    tests = []
    for r in results:
        number = r.lesson.split("_", 1)[0].lstrip("0") or "0"
        for i, o in enumerate(r.outcomes, 1):
            text = o.feedback
            if o.warnings and not o.passed:
                text += "\n\nWarnings from your code:\n" + "\n".join(o.warnings)
            if o.printed and not o.passed:
                text += "\n\nYour code printed:\n" + o.printed[-1000:]
            tests.append({
                "name": f"{r.lesson}: {o.title}",
                "number": f"{number}.{i}",
                "score": round(float(o.score), 6),
                "max_score": float(o.points),
                "status": "passed" if o.passed else "failed",
                "output": text,
                "visibility": o.visibility,
            })
        if not r.outcomes and r.note:
            output += f"\n{r.lesson}: {r.note}"
    total, max_total = sum(r.score for r in results), sum(r.max_score for r in results)
    output = f"{_points(total)}/{_points(max_total)} points.\n{output.strip()}".strip()
    return {
        "score": round(float(total), 6),
        "execution_time": round(float(elapsed), 3),
        "output": output,
        "visibility": "visible",
        "stdout_visibility": "hidden",
        "extra_data": dict(extra_data or {}, max_score=float(max_total)),
        "tests": tests,
    }
