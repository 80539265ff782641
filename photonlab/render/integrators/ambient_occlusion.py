"""Ambient occlusion (``method="ao"``, the slide "Ambient Occlusion"): every pixel shaded by
the fraction of cosine-weighted rays from the surface it sees that travel a maximum distance
unblocked, the stage :func:`photonlab.stages.ambient_occlusion.ambient_occlusion`.
"""

import numpy as np

from ...geometry import scene_geometry

from ..ao import scene_ambient_occlusion
from ..camera import adaptive_camera_rays
from ..surfaces import facing_normal
from .base import Accumulator, Integrator


class AmbientOcclusion(Integrator):
    """Ambient occlusion of what the eye sees first (no mirrors or glass followed)."""

    stages = ("ambient_occlusion",)

    def render_task(self, task):
        scene, s = self.scene, self.settings
        rng = np.random.default_rng(task.seed)
        acc = Accumulator(task, s.width)
        origin, direction, pixel, weight = acc.timed("camera", adaptive_camera_rays, scene, s.width, s.height,
                                                     s.spp, s.edge_spp, rng, (task.start, task.stop))
        hit = scene_geometry(scene).intersect(origin, direction)
        ok = hit.hit
        n = facing_normal(hit.normal[ok], direction[ok])
        vis = acc.timed("ao", scene_ambient_occlusion, scene, hit.point[ok], n, rng, s.ao_rays,
                        s.ao_distance * scene.scale, self.pipeline)
        acc.add("ao", pixel[ok], np.repeat((vis * weight[ok])[:, None], 3, axis=1))
        return acc.result
