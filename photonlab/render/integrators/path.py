"""Brute-force path tracing (``method="path"``): the project's ground truth, against which the
photon mapper is compared (:mod:`photonlab.render.path`). It calls no stage of the pipeline.

A task is a few rows with some of their samples, so memory stays bounded at any image size
and any number of samples per pixel.
"""

import numpy as np

from ..camera import camera_rays
from ..path import trace_paths
from ..surfaces import environment_radiance, has_environment
from .base import Accumulator, Integrator, Task

#: Eye paths per path-tracing task: about 150 MB of path state in flight per worker.
PATH_RAYS_PER_TASK = 1 << 17


class PathTracing(Integrator):
    """Path tracing with ``settings.spp`` samples per pixel."""

    def tasks(self, seed):
        """Tasks of at most PATH_RAYS_PER_TASK eye paths: a few rows with all their samples,
        or one row with some of them."""
        w, h, spp = self.settings.width, self.settings.height, self.settings.spp
        per_pass = max(1, min(spp, PATH_RAYS_PER_TASK // w))
        passes = [per_pass] * (spp // per_pass) + ([spp % per_pass] if spp % per_pass else [])
        rows = max(1, PATH_RAYS_PER_TASK // (w * per_pass))
        bands = [(a, min(a + rows, h)) for a in range(0, h, rows)]
        seeds = seed.spawn(len(bands) * len(passes))
        return [Task(a, b, seeds[i * len(passes) + j], n)
                for i, (a, b) in enumerate(bands) for j, n in enumerate(passes)]

    def task_size(self, task):
        return (task.stop - task.start) * self.settings.width * task.samples

    def render_task(self, task):
        scene, s = self.scene, self.settings
        rng = np.random.default_rng(task.seed)
        acc = Accumulator(task, s.width)
        origin, direction, pixel = acc.timed("camera", camera_rays, scene.camera, s.width, s.height, task.samples,
                                             rng, (task.start, task.stop))
        env = (lambda d: environment_radiance(scene, d)) if has_environment(scene) else None
        radiance = acc.timed("path", trace_paths, scene, origin, direction, rng, 64, env)
        acc.add("path", pixel, radiance / s.spp)
        acc.result.size = self.task_size(task)
        return acc.result
