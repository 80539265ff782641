"""Procedural scenes: geometry and daylight made by code (see ``docs/scenes.md``).

- :mod:`.fractal`: diamond-square and fBm heightfields, grid triangulation, boxes;
- :mod:`.fractal_box`: the Box with fractal walls, and the photon-cost benchmark;
- :mod:`.matterhorn`: the "Little Matterhorn" landscape;
- :mod:`.mies`: the "Mies house" glass pavilion;
- :mod:`.solar`: the sun's position (NOAA / Spencer) and colour (air mass, Rayleigh and
  aerosol optical depths).

The scenes are registered in :data:`photonlab.scenes.generators.GENERATED`. The two
daylight scenes write their scene files with :func:`daylight_scene`.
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


#: The ``units`` of the daylight scenes' files.
DAYLIGHT_UNITS = "metres; irradiance in W/m² per RGB channel (the sun model's units)"


def daylight_scene(name, source, options, day, position, direction, fov_deg, materials, **surfaces):
    """The JSON tree of a daylight scene: its surfaces under the sun and sky of ``day``.

    What the Matterhorn and the Mies house write alike: the generator's options (so the
    file says how to make it again), the sun's position, a camera with +y up, and the
    sun (and the sky dome, if the options ask for it and the loader knows it) as lights.

    Parameters
    ----------
    name : str
        The scene's name, also the generator's.
    source : str
        What made the scene, for the file's ``source``.
    options : dict
        Every option of the generator, as the file records them; ``options["sky"]`` asks
        for the sky dome.
    day : photonlab.scenes.procedural.solar.Daylight
    position, direction : ndarray of shape (3,)
        The camera's position and (unit) view direction.
    fov_deg : float
        The camera's field of view.
    materials : dict
    **surfaces
        ``quads`` and ``meshes``, in the order the file lists them.

    Returns
    -------
    dict
    """
    return {
        "name": name,
        "units": DAYLIGHT_UNITS,
        "source": source,
        "generator": {"scene": name, "options": options},
        "sun": {"elevation_deg": day.position.elevation_deg, "azimuth_deg": day.position.azimuth_deg,
                "air_mass": day.air_mass},
        "camera": {"position": position.tolist(), "direction": direction.tolist(), "up": [0.0, 1.0, 0.0],
                   "fov_deg": fov_deg},
        "materials": materials,
        "lights": day.lights(sky=options["sky"] and sky_supported()),
        **surfaces,
    }
