"""photonlab: Jensen's two-pass photon mapping, one stage at a time, in pure NumPy.

The API, all importable from ``photonlab`` itself:

- :func:`load_scene`, :func:`parse_scene`   scenes from a built-in name, a JSON file or a tree
- :class:`Scene`                            the scene as arrays (triangles, spheres, lights)
- :class:`Pipeline`                         the named, swappable stages of the lecture
- :func:`trace_photons` -> :class:`PhotonMaps`   the photon tracing pass
- :func:`settings_for`, :class:`RenderSettings`   settings of the rendering pass, which
  :func:`photonlab.render.renderer.render` runs (the four terms, path tracing, AO)
- :func:`save_photon_maps`, :func:`load_photon_maps`   the ``.npz`` of ``photonlab trace``
- :func:`show_photons`, :func:`write_html`  the 3D view (window, PNG, notebook, offline page)
- :class:`PhotonlabError`                   what every bad input raises

and the packages, organised the way the lecture runs:

- :mod:`photonlab.scenes`     scenes as data (JSON), the built-in ``cornell`` and ``box``
- :mod:`photonlab.geometry`   batched ray casting (triangles, spheres, a BVH)
- :mod:`photonlab.stages`     the lecture's stages, each a small pure function
- :mod:`photonlab.pipeline`   the named, swappable stages
- :mod:`photonlab.tracer`     the photon tracing pass
- :mod:`photonlab.photonmap`  the photon maps and their kd-trees
- :mod:`photonlab.render`     the rendering pass
- :mod:`photonlab.grading`    the autograder

Importing ``photonlab`` is cheap: every name above is loaded on first use (lazy_loader), so
``dir(photonlab)`` and ``help(photonlab)`` list the API without ``import photonlab`` paying
for NumPy-heavy modules, pyvista or matplotlib.
"""

import lazy_loader as _lazy

__version__ = "0.1.0"

__getattr__, _lazy_dir, __all__ = _lazy.attach(
    __name__,
    submodules=["errors", "geometry", "grading", "io", "photonmap", "pipeline", "render", "scenes", "stages",
                "tracer", "viewer"],
    submod_attrs={
        "scenes": ["load_scene", "parse_scene", "Scene"],
        "pipeline": ["Pipeline"],
        "tracer": ["trace_photons", "PhotonMaps", "StoredPhotons"],
        # Not render() itself: photonlab.render is the package of the rendering pass.
        "render.renderer": ["settings_for", "RenderSettings"],
        "io": ["save_photon_maps", "load_photon_maps"],
        "viewer": ["show_photons", "write_html"],
        "errors": ["PhotonlabError", "SceneError", "OptionError", "StageError"],
    },
)
__all__ = [*__all__, "__version__"]


def __dir__():
    return sorted(__all__)
