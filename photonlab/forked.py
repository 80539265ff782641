"""One call computed in a forked child process while the caller goes on with its own work.

The tracing pass fills two maps from two independent random streams; on two cores the
caustic map can be filled in a child while the parent fills the global map, and the maps
are the same, bit for bit, as one after the other. A forked child inherits the parent's
memory (the scene, its acceleration structure, a student's stage functions), so only the
result travels back, through a pipe. The child's warnings travel back with it and are
raised again in the parent, and so is its error.
"""

from __future__ import annotations

import os
import traceback
import warnings

from .errors import OptionError, StageError


def can_fork():
    """Whether this platform forks (Linux, macOS); elsewhere the callers work in-process."""
    return hasattr(os, "fork")


def default_workers():
    """The cores this process may use (a container or taskset may allow fewer than the machine has)."""
    if not can_fork():
        return 1
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:
        cores = os.cpu_count() or 1
    return max(1, cores)


def raise_child_error(exc, text, what):
    """Raise, in the parent, an error a forked ``what`` sent back: a
    :class:`~photonlab.errors.StageError` or :class:`~photonlab.errors.OptionError` (a
    student's stage, a bad option) as it was, any other as a RuntimeError that quotes the
    child's traceback ``text``."""
    if isinstance(exc, (StageError, OptionError)):
        raise exc
    raise RuntimeError(f"{what} failed:\n{text}") from exc


def _child(fn, conn):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            value, error = fn(), None
        except BaseException as exc:  # noqa: BLE001 - sent to the parent, which raises it
            value, error = None, (exc, traceback.format_exc())
    raised = [(str(w.message), w.category) for w in caught]
    try:
        conn.send((value, raised, error))
    except Exception as exc:  # noqa: BLE001 - an unpicklable error or result
        conn.send((None, raised, (None, f"the forked call's result could not be sent back: {exc!r}\n"
                                        f"{error[1] if error else ''}")))
    conn.close()


class ForkedCall:
    """``fn()`` computed in a forked child; :meth:`result` waits for it.

    Parameters
    ----------
    fn : callable
        Called with no arguments in the child. It reads whatever the parent had in memory
        when the call was made; its result must pickle.

    Examples
    --------
    >>> call = ForkedCall(lambda: sum(range(10)))  # doctest: +SKIP
    >>> call.result()                              # doctest: +SKIP
    45
    """

    def __init__(self, fn):
        import multiprocessing as mp

        ctx = mp.get_context("fork")
        self._conn, child_end = ctx.Pipe(duplex=False)
        self._proc = ctx.Process(target=_child, args=(fn, child_end), daemon=True)
        self._proc.start()
        child_end.close()

    def cancel(self):
        """Stop the child, if it still runs (the caller failed or was interrupted)."""
        self._conn.close()
        if self._proc.is_alive():
            self._proc.terminate()
        self._proc.join()

    def result(self, stacklevel=2):
        """The call's value. The child's warnings are raised here again (``stacklevel`` as
        for :func:`warnings.warn`, counted from the caller of this method), and its error:
        a KeyboardInterrupt as it was, any other as :func:`raise_child_error` raises it."""
        try:
            try:
                # Read before joining: a large result fills the pipe, and the child waits
                # until it is read.
                value, raised, error = self._conn.recv()
            except EOFError:
                self._proc.join()
                raise RuntimeError(f"a forked worker died before it was done (exit code {self._proc.exitcode}; "
                                   "out of memory?)") from None
            self._proc.join()
        finally:
            self.cancel()  # a no-op unless interrupted (Ctrl-C) while waiting
        for message, category in raised:
            warnings.warn(message, category, stacklevel=stacklevel + 1)
        if error is not None:
            if isinstance(error[0], KeyboardInterrupt):
                raise error[0]
            raise_child_error(*error, "a forked worker")
        return value
