"""What every integrator shares: tasks of image rows, and per-task accumulation of radiance.

An integrator is built once in the parent process (:meth:`Integrator.__init__` does the work
that every task shares, such as the photon maps' trees) and then renders tasks, possibly in
forked worker processes that inherit it (:mod:`photonlab.render.parallel`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np


@dataclass
class TaskResult:
    """The rows ``[start, stop)`` of one task: images by term, seconds by phase."""

    start: int
    stop: int
    images: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)
    cache_points: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    size: int = 1
    #: What the tasks that come after this one take over from it (:attr:`Task.after`).
    handoff: object = None


class Task:
    """One task: image rows ``[start, stop)``, a random stream, and (path tracing) samples.

    ``after`` lists the tasks (by their place in the task list) whose results this one takes
    over: it is started once they are done, with their :attr:`TaskResult.handoff` in
    ``inherited`` (:func:`photonlab.render.parallel.run_tasks`), in the order of ``after``.
    """

    def __init__(self, start, stop, seed, samples=0, after=()):
        self.start, self.stop, self.seed, self.samples = int(start), int(stop), seed, samples
        self.after = tuple(int(i) for i in after)
        self.inherited = ()

    def with_inherited(self, inherited):
        """A copy of the task carrying the handoffs of the tasks in ``after``."""
        task = Task(self.start, self.stop, self.seed, self.samples, self.after)
        task.inherited = tuple(inherited)
        return task


class Accumulator:
    """Radiance splatted to the pixels of a task's rows, by term; phases timed."""

    def __init__(self, task, width):
        self.task, self.width = task, width
        self.n_pix = (task.stop - task.start) * width
        self.result = TaskResult(task.start, task.stop)

    def add(self, name, pixel, radiance):
        """Add ``radiance (k, 3)`` to image ``name`` at flat image indices ``pixel (k,)``."""
        img = self.result.images.setdefault(name, np.zeros((self.n_pix, 3)))
        local = pixel - self.task.start * self.width
        for c in range(3):
            img[:, c] += np.bincount(local, weights=radiance[:, c], minlength=self.n_pix)

    def timed(self, name, fn, *args, **kwargs):
        """``fn(*args, **kwargs)``, its seconds added to phase ``name``."""
        t0 = time.perf_counter()
        out = fn(*args, **kwargs)
        t = self.result.timings
        t[name] = t.get(name, 0.0) + time.perf_counter() - t0
        return out


class Integrator:
    """A method of the rendering pass.

    Subclasses set :attr:`uses_photons` (and :attr:`caustic_photons`) and implement
    :meth:`render_task`; the photon maps, when used, are traced before the integrator is
    built and handed to it.

    Parameters
    ----------
    scene : Scene
    settings : photonlab.render.renderer.RenderSettings
    pipeline : photonlab.pipeline.Pipeline
        The stages to call.
    maps : photonlab.tracer.PhotonMaps or None
    rng : numpy.random.Generator
        For the work shared by every task.
    """

    #: The rendering stages it calls (the tracing pass's come with ``uses_photons``).
    stages = ()
    #: Whether the photon tracing pass runs first.
    uses_photons = False
    #: Whether that pass also fills a caustics map.
    caustic_photons = False
    #: Whether it traces photons of its own (progressive passes): the tracing stages are used.
    traces_photons = False
    #: ``on_progress(units)``, set by the renderer's progress bar, for integrators that
    #: report progress within a task (a task's ``size`` counts the rest).
    on_progress = None

    def __init__(self, scene, settings, pipeline, maps=None, rng=None):
        # Validated here too: an integrator built by hand (a lesson, a test) then gets the
        # automatic values (spp = 0 is "about a million eye samples") and clear errors.
        settings = settings.validated() if hasattr(settings, "validated") else settings
        self.scene, self.settings, self.pipeline, self.maps = scene, settings, pipeline, maps
        self.timings = {}

    @classmethod
    def passes_on_for(cls, settings):
        """Whether, with these settings, bands take over what earlier bands learned (:meth:`tasks`)."""
        return False

    @property
    def passes_on(self):
        return self.passes_on_for(self.settings)

    def tasks(self, seed):
        """The tasks of the image: ``settings.bands`` bands of rows, each its own stream.

        With :attr:`passes_on`, the bands come in two waves. The first, third, fifth, ...
        band (the even places 0, 2, 4, ...) start from nothing; each band in between comes
        after the first-wave bands above it and the one just below it, and starts from their
        irradiance cache records. Its rows along both edges are then covered by its
        neighbours' records, as one cache for the whole image would cover them, and so are
        the points it sees in mirrors and glass, which lie anywhere in the scene: bands of
        their own caches each covered them anew (a quarter of the Box's records at 512 × 512
        in four bands). A second-wave band waits only for the first-wave bands down to the
        one below it, so the workers never all wait for the first wave to end. Which band
        takes over from which depends only on the bands, so the image does not depend on how
        many workers render them, or in what order they finish.

        Parameters
        ----------
        seed : numpy.random.SeedSequence
        """
        s = self.settings
        n_bands = min(s.bands, s.height)
        edges = np.linspace(0, s.height, n_bands + 1).astype(int)
        seeds = seed.spawn(n_bands)
        passes_on = self.passes_on

        def after(i):
            return tuple(range(0, min(i + 2, n_bands), 2)) if passes_on and i % 2 else ()

        return [Task(a, b, seeds[i], after=after(i)) for i, (a, b) in enumerate(zip(edges[:-1], edges[1:]))]

    def progress_total(self, tasks):
        """Units of progress of ``tasks`` (bands; path tracing counts samples)."""
        return sum(self.task_size(t) for t in tasks)

    def task_size(self, task):
        return 1

    def render_task(self, task):
        """Render one task; return a :class:`TaskResult`."""
        raise NotImplementedError(f"{type(self).__name__}.render_task")
