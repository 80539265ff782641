"""Work on a Dask cluster (``--scheduler local|tcp://HOST:PORT``), an optional extra.

Tracing, rendering and class grading are embarrassingly parallel: independent tasks, each
with its own seed from ``SeedSequence.spawn``. Here they are handed to ``dask.distributed``
as they are; the split into tasks is decided by the caller and never by the cluster's size,
so the same seed gives the same result on one worker, two or a hundred.

Dask is imported only when a scheduler is asked for: ``pip install "photonlab[dask]"``.
"""

from __future__ import annotations

import contextlib
import os

from .errors import OptionError

INSTALL = 'pip install "photonlab[dask]"  (or: pip install "dask[distributed]")'


def _distributed():
    try:
        from dask import distributed
    except ImportError:
        raise OptionError(f"--scheduler needs Dask, which is not installed; install it with {INSTALL}") from None
    return distributed


def check_scheduler(address):
    """Check a ``--scheduler`` value before any work starts; raise OptionError if it is wrong.

    ``local`` (a cluster on this machine) and ``tcp://``, ``tls://``, ``ws://``, ``wss://``
    or ``inproc://`` addresses are accepted; Dask must be installed.
    """
    if not isinstance(address, str):
        return address
    if address != "local" and "://" not in address:
        raise OptionError(f"--scheduler {address!r}: give 'local' (a cluster on this machine) or the scheduler's "
                          "address, such as tcp://10.0.0.5:8786 (printed by 'dask scheduler')")
    _distributed()
    return address


@contextlib.contextmanager
def connect(scheduler, workers=None):
    """A ``distributed.Client`` for ``scheduler``, closed on exit if opened here.

    Parameters
    ----------
    scheduler : str or distributed.Client
        ``"local"`` starts a ``LocalCluster`` of ``workers`` single-threaded processes (the
        cores by default); an address such as ``"tcp://host:8786"`` connects to a running
        scheduler; a Client is used as it is (and left open).
    workers : int, optional
        Worker processes of a local cluster.
    """
    if not isinstance(scheduler, str):
        yield scheduler
        return
    check_scheduler(scheduler)
    distributed = _distributed()
    if scheduler == "local":
        n = workers or (len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)
        with distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                      dashboard_address=None) as cluster, distributed.Client(cluster) as client:
            yield client
        return
    try:
        client = distributed.Client(scheduler, timeout="20s")
    except (OSError, TimeoutError) as exc:
        raise OptionError(f"--scheduler {scheduler}: cannot reach the scheduler ({exc}); start one with "
                          "'dask scheduler' and workers with 'dask worker ADDRESS'") from None
    with client:
        yield client


def map_on_cluster(client, fn, shared, items, done=None, after=None):
    """``[fn(shared, item) for item in items]``, each call a task of the cluster.

    ``shared`` (the scene, the integrator with its photon maps) is sent once to every
    worker (``scatter(broadcast=True)``), not once per task; results come back in the order
    of ``items``, and ``done(result)`` is called as each arrives. With ``after`` (for each
    item, a tuple of the places of earlier items), item i's call is ``fn(shared, item,
    *results of after[i])``, run by the cluster once those are done: a graph of futures.
    """
    distributed = _distributed()
    after = [()] * len(items) if after is None else [tuple(a) for a in after]
    if len(after) != len(items) or any(not 0 <= j < i for i, a in enumerate(after) for j in a):
        raise ValueError("after must give, for every item, the places of items before it in the list")
    # In a list, so that a tuple or dict is sent as one object, not scattered item by item.
    [ref] = client.scatter([shared], broadcast=True, hash=False)
    futures = []
    for item, earlier in zip(items, after):
        futures.append(client.submit(fn, ref, item, *(futures[j] for j in earlier), pure=False))
    index = {f.key: i for i, f in enumerate(futures)}
    out = [None] * len(futures)
    try:
        for fut in distributed.as_completed(futures):
            out[index[fut.key]] = result = fut.result()
            if done:
                done(result)
    finally:
        client.cancel(futures)
        client.cancel(ref)
    return out


def run_all(scheduler, fn, shared, items, done=None):
    """``[fn(shared, item) for item in items]``: in this process, one after another, when
    ``scheduler`` is None, else on that cluster (:func:`connect`, :func:`map_on_cluster`).
    The results are the same either way, in the order of ``items``."""
    if scheduler is None:
        out = []
        for item in items:
            out.append(fn(shared, item))
            if done:
                done(out[-1])
        return out
    with connect(scheduler) as client:
        return map_on_cluster(client, fn, shared, items, done)
