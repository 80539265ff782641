"""The global map's irradiance on patches of the Cornell box and the Box, against the path
tracer.

Photon power landing on a patch divided by its area estimates the irradiance there (every
photon stored on a diffuse surface is in the global map, direct hits included). The path
tracer estimates the same irradiance independently: E = π · mean(L_in) over points uniform
on the patch and cosine-weighted directions. Both estimates are unbiased, so they must agree
within their combined standard error.
"""

import numpy as np
import pytest

from photonlab.render.path import trace_paths
from photonlab.render.surfaces import emitted_radiance
from photonlab.scenes import load_scene
from photonlab.stages.sampling import cosine_hemisphere, to_world
from photonlab.tracer import trace_photons

# (name, a corner, edge u, edge v, normal): 80 mm squares on the walls.
PATCHES = [
    ("floor", (240, 0, 380), (80, 0, 0), (0, 0, 80), (0, 1, 0)),
    ("floor front", (380, 0, 40), (80, 0, 0), (0, 0, 80), (0, 1, 0)),
    ("ceiling", (100, 548.8, 100), (80, 0, 0), (0, 0, 80), (0, -1, 0)),
    ("back", (240, 300, 559.2), (80, 0, 0), (0, 80, 0), (0, 0, -1)),
    ("green wall", (0, 300, 300), (0, 80, 0), (0, 0, 80), (1, 0, 0)),
]


@pytest.mark.parametrize("scene_name", ["cornell", "box"])
def test_global_map_irradiance_on_patches_matches_path_tracing(scene_name):
    scene = load_scene(scene_name)
    g = trace_photons(scene, 1_000_000, 0, rng=21).global_map
    rng = np.random.default_rng(22)
    failures = []
    for name, corner, eu, ev, normal in PATCHES:
        corner, eu, ev, normal = (np.array(v, dtype=float) for v in (corner, eu, ev, normal))
        rel = g.position - corner
        s, t = rel @ eu / (eu @ eu), rel @ ev / (ev @ ev)
        on = (np.abs(rel @ normal) < 1e-3) & (s >= 0) & (s < 1) & (t >= 0) & (t < 1)
        area = np.linalg.norm(np.cross(eu, ev))
        e_photons = g.power[on].sum(axis=0) / area
        # Photon counts are close to Poisson; power per photon varies little.
        se_photons = np.sqrt((g.power[on] ** 2).sum(axis=0)) / area

        n = 40_000
        st = rng.random((n, 2))
        p = corner + st[:, :1] * eu + st[:, 1:] * ev + 1e-3 * normal
        nr = np.tile(normal, (n, 1))
        u = rng.random((n, 2))
        d = to_world(cosine_hemisphere(u[:, 0], u[:, 1]), nr)
        # trace_paths counts the light's emission as seen along d: that is direct light here.
        samples = np.pi * trace_paths(scene, p, d, rng)
        e_path = samples.mean(axis=0)
        se_path = samples.std(axis=0) / np.sqrt(n)
        z = np.abs(e_photons - e_path) / np.hypot(se_photons, se_path)
        if z.max() > 4.5:
            failures.append(f"{name}: photons {e_photons} vs path {e_path} (z = {z.max():.1f})")
    assert not failures, "; ".join(failures)
