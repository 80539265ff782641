"""photonlab: Jensen's two-pass photon mapping, one stage at a time, in pure NumPy.

The package is organised the way the lecture runs:

- :mod:`photonlab.scenes`     scenes as data (JSON), the built-in ``cornell`` and ``box``
- :mod:`photonlab.geometry`   batched ray casting (triangles, spheres, a BVH)
- :mod:`photonlab.stages`     the lecture's stages, each a small pure function
- :mod:`photonlab.pipeline`   the named, swappable stages
- :mod:`photonlab.tracer`     the photon tracing pass
- :mod:`photonlab.photonmap`  the photon maps and their kd-trees

Importing ``photonlab`` is cheap: heavy modules (pyvista, matplotlib) are imported only by
the functions that need them.
"""

__version__ = "0.1.0"

__all__ = ["__version__", "load_scene", "Pipeline", "trace_photons"]


def __getattr__(name):
    # Lazy re-exports keep ``import photonlab`` (and the CLI's start-up) fast.
    if name == "load_scene":
        from .scenes import load_scene

        return load_scene
    if name == "Pipeline":
        from .pipeline import Pipeline

        return Pipeline
    if name == "trace_photons":
        from .tracer import trace_photons

        return trace_photons
    raise AttributeError(f"module 'photonlab' has no attribute {name!r}")
