"""Tasks of an image on worker processes, one per core.

The workers are forked from the process that built the integrator and receive it as their
argument: a forked child inherits the parent's memory, so the photon maps and their trees
are never pickled and no module holds them. Only the small tasks and the finished rows travel
through queues. Where ``fork`` is missing (or with one worker) the tasks run in-process.

A task may come after others (:attr:`~.integrators.base.Task.after`): it is queued once they
are done and receives what they hand on (a band, its neighbours' irradiance cache records).
The handoffs travel with the task; which task takes over from which is fixed by the task
list, so the result does not depend on the workers or on the order in which tasks finish.

On a Dask cluster (``client``) the integrator is pickled once and sent to every worker
(:func:`photonlab.cluster.map_on_cluster`); each task then sends only its rows' seed and
brings back its rows.
"""

from __future__ import annotations

import os
import queue
import traceback

from ..forked import raise_child_error


def _serve(integrator, tasks, results):
    while True:
        item = tasks.get()
        if item is None:
            return
        i, inherited = item
        try:
            results.put((i, integrator.render_task(_with(integrator.task_list[i], inherited)), None))
        except BaseException as exc:  # noqa: BLE001 - sent to the parent, which raises it
            results.put((i, None, (exc, traceback.format_exc())))


def _render_one(integrator, task, *earlier):
    # On a cluster the results of the tasks in task.after arrive as arguments.
    return integrator.render_task(_with(task, tuple(r.handoff for r in earlier)))


def _with(task, inherited):
    """``task`` carrying the handoffs it inherits (a plain item of map_forked as it is)."""
    return task.with_inherited(inherited) if hasattr(task, "with_inherited") else task


class _Ready:
    """Which tasks may start: those whose ``after`` tasks are all done, in the order of the list.

    Parameters
    ----------
    tasks : list of Task
        Plain items (map_forked's) come after nothing.

    Attributes
    ----------
    order : list of int
        Every task, each after those it comes after: the tasks that need nothing in the order
        of the list, then those that need only them, and so on.

    Raises
    ------
    ValueError
        If a task comes after itself or a task not in the list, or the tasks wait for each
        other in a circle.
    """

    def __init__(self, tasks):
        self.after = [tuple(getattr(task, "after", ())) for task in tasks]
        for i, after in enumerate(self.after):
            bad = [j for j in after if not 0 <= j < len(tasks) or j == i]
            if bad:
                raise ValueError(f"task {i} comes after tasks {bad}, which are not other tasks of the list "
                                 f"(0 to {len(tasks) - 1})")
        self.order, placed = [], set()
        while len(self.order) < len(tasks):
            ready = [i for i in range(len(tasks)) if i not in placed and placed.issuperset(self.after[i])]
            if not ready:
                raise ValueError("the tasks wait for each other in a circle; no task can start")
            self.order += ready
            placed.update(ready)
        self.results = {}
        self.waiting = list(self.order)

    def finished(self, i, result):
        self.results[i] = result

    def inherited(self, i):
        """The handoffs of the tasks task ``i`` comes after, in the order of its ``after``."""
        return tuple(self.results[j].handoff for j in self.after[i])

    def take(self):
        """Pop the tasks that may start now, each as ``(index, inherited handoffs)``."""
        ready = [i for i in self.waiting if all(j in self.results for j in self.after[i])]
        self.waiting = [i for i in self.waiting if i not in ready]
        return [(i, self.inherited(i)) for i in ready]


class _Calls:
    """``fn`` in the shape :func:`run_tasks` renders: a task ``(i, item)`` gives ``(i, fn(item))``."""

    def __init__(self, fn):
        self.fn = fn

    def render_task(self, task):
        return task[0], self.fn(task[1])


def map_forked(fn, items, workers):
    """``[fn(item) for item in items]``, the items shared among ``workers`` forked processes.

    The children inherit the parent's memory (whatever ``fn`` reads is never pickled); only
    the items and the results travel. In-process with one worker or without ``fork``.

    Parameters
    ----------
    fn : callable
    items : list
    workers : int

    Returns
    -------
    list
        The results, in the order of ``items``.
    """
    if workers <= 1 or len(items) <= 1 or not hasattr(os, "fork"):
        return [fn(x) for x in items]
    done = run_tasks(_Calls(fn), list(enumerate(items)), workers)
    return [r for _, r in sorted(done, key=lambda pair: pair[0])]


def run_tasks(integrator, tasks, workers, done=None, client=None):
    """Render every task; call ``done(result)`` as each finishes. Returns the results.

    Parameters
    ----------
    integrator : photonlab.render.integrators.base.Integrator
    tasks : list of Task
    workers : int
        Forked processes (ignored with ``client``).
    done : callable, optional
    client : distributed.Client, optional
        Render the tasks on this Dask cluster instead.
    """
    schedule = _Ready(tasks)
    if client is not None:
        from ..cluster import map_on_cluster

        # Submitted in the schedule's order, each task after the earlier ones it needs.
        place = {i: k for k, i in enumerate(schedule.order)}
        return map_on_cluster(client, _render_one, integrator, [tasks[i] for i in schedule.order], done,
                              after=[tuple(place[j] for j in schedule.after[i]) for i in schedule.order])
    if workers <= 1 or len(tasks) <= 1 or not hasattr(os, "fork"):
        out = []
        for i in schedule.order:
            out.append(integrator.render_task(_with(tasks[i], schedule.inherited(i))))
            schedule.finished(i, out[-1])
            if done:
                done(out[-1])
        return out
    import multiprocessing as mp

    ctx = mp.get_context("fork")
    integrator.task_list = tasks
    todo, finished = ctx.SimpleQueue(), ctx.Queue()
    procs = [ctx.Process(target=_serve, args=(integrator, todo, finished), daemon=True)
             for _ in range(min(workers, len(tasks)))]
    for p in procs:
        p.start()
    out = []
    try:
        queued = 0

        def queue_ready():
            nonlocal queued
            for item in schedule.take():
                todo.put(item)
                queued += 1
            if queued == len(tasks):
                for _ in procs:
                    todo.put(None)

        queue_ready()
        while len(out) < len(tasks):
            try:
                i, result, error = finished.get(timeout=0.5)
            except queue.Empty:
                if not any(p.is_alive() for p in procs):
                    raise RuntimeError("every render worker died before the image was done (out of memory?)") \
                        from None
                continue
            if error is not None:
                raise_child_error(*error, "a render worker")
            out.append(result)
            if done:
                done(result)
            if queued < len(tasks):
                schedule.finished(i, result)
                queue_ready()
    finally:
        for p in procs:
            if p.is_alive():
                p.terminate()
            p.join()
        del integrator.task_list
    return out
