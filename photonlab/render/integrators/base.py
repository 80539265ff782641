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


class Task:
    """One task: image rows ``[start, stop)``, a random stream, and (path tracing) samples."""

    def __init__(self, start, stop, seed, samples=0):
        self.start, self.stop, self.seed, self.samples = int(start), int(stop), seed, samples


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
        self.scene, self.settings, self.pipeline, self.maps = scene, settings, pipeline, maps
        self.timings = {}

    def tasks(self, seed):
        """The tasks of the image: ``settings.bands`` bands of rows, each its own stream.

        Parameters
        ----------
        seed : numpy.random.SeedSequence
        """
        s = self.settings
        n_bands = min(s.bands, s.height)
        edges = np.linspace(0, s.height, n_bands + 1).astype(int)
        seeds = seed.spawn(n_bands)
        return [Task(a, b, seeds[i]) for i, (a, b) in enumerate(zip(edges[:-1], edges[1:]))]

    def progress_total(self, tasks):
        """Units of progress of ``tasks`` (bands; path tracing counts samples)."""
        return sum(self.task_size(t) for t in tasks)

    def task_size(self, task):
        return 1

    def render_task(self, task):
        """Render one task; return a :class:`TaskResult`."""
        raise NotImplementedError(f"{type(self).__name__}.render_task")
