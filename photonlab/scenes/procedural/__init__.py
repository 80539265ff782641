"""Procedural scenes: geometry and daylight made by code (see ``docs/scenes.md``).

- :mod:`.fractal`: diamond-square and fBm heightfields, grid triangulation, boxes;
- :mod:`.fractal_box`: the Box with fractal walls, and the photon-cost benchmark;
- :mod:`.matterhorn`: the "Little Matterhorn" landscape;
- :mod:`.mies`: the "Mies house" glass pavilion;
- :mod:`.solar`: the sun's position (NOAA / Spencer) and colour (air mass, Rayleigh and
  aerosol optical depths).

The scenes are registered in :data:`photonlab.scenes.generators.GENERATED`.
"""

import functools


@functools.lru_cache(maxsize=1)
def sky_supported():
    """bool: the scene loader knows the ``{"type": "sky"}`` light.

    The daylight scenes add a sky dome only then, so they load with the sun alone otherwise.
    """
    from ...errors import SceneError
    from ..loader import parse_scene

    try:
        # A whole (tiny) scene: the loader rejects one without a surface for photons.
        parse_scene({"materials": {"m": {"type": "diffuse", "reflectance": [0.5, 0.5, 0.5]}},
                     "quads": [{"material": "m", "vertices": [[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 0]]}],
                     "lights": [{"type": "sky", "radiance": [1.0, 1.0, 1.0]}]}, origin="sky probe")
    except SceneError:
        return False
    return True
