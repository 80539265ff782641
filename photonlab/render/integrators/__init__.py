"""The integrators of the rendering pass, one small module each, in a registry.

An integrator turns a scene (and, for photon mapping, its photon maps) into an image, one
task of the image at a time (:class:`~.base.Integrator`). ``photonlab render --method NAME``
picks one by name:

==========  =========================================  =====================================
name        what it computes                           module
==========  =========================================  =====================================
photon      the four terms: direct, specular,          :mod:`.photon`
            caustics, indirect (Jensen's two passes)
global      the global map's estimate, seen directly   :mod:`.global_map`
path        brute-force path tracing (ground truth)    :mod:`.path`
ao          ambient occlusion                          :mod:`.ambient_occlusion`
sppm        progressive photon mapping: shrinking      :mod:`.sppm`
            radii, consistent (Hachisuka and Jensen)
==========  =========================================  =====================================

A new method is a new module with an :class:`~.base.Integrator` subclass and a line here.
"""

import importlib

#: The four terms of the slide "Rendering Equation Solution", as ``method="photon"`` renders them.
TERMS = ("direct", "specular", "caustics", "indirect")

#: Method name -> "module:class" of its integrator (imported when it is used).
INTEGRATORS = {
    "photon": "photonlab.render.integrators.photon:PhotonMapping",
    "global": "photonlab.render.integrators.global_map:GlobalMap",
    "path": "photonlab.render.integrators.path:PathTracing",
    "ao": "photonlab.render.integrators.ambient_occlusion:AmbientOcclusion",
    "sppm": "photonlab.render.integrators.sppm:ProgressivePhotonMapping",
}


def integrator_class(method):
    """The integrator class of a method name (one of :data:`INTEGRATORS`)."""
    module, name = INTEGRATORS[method].split(":")
    return getattr(importlib.import_module(module), name)
