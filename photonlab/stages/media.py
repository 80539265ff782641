"""Which glass a ray travels in (slide "Photon scattering": refraction at glass).

The tracer and the renderer follow each ray's medium; :func:`glass_crossing` gives the
relative index of refraction ``η_1 / η_2`` at a glass surface and the medium after it.
"""

import numpy as np


#: The medium of a ray that is in no glass.
AIR = -1


def glass_crossing(medium, material, ior_table):
    """Relative index of refraction at glass, and the medium a transmitted ray goes on in.

    Whether a ray enters or leaves glass is decided by the medium it travels in, never by
    the winding of the triangle it hits: every ray starts in air, entering glass of
    material m puts it in m, and the next surface of m it meets lets it out. So a slab wound
    inwards, outwards or both ways refracts the same. An open glass surface (a single
    sheet) is a way in; the ray is inside until it meets that material again.

    Parameters
    ----------
    medium : ndarray of shape (N,) int
        The material index of the glass each ray is in, ``AIR`` (-1) outside all glass.
    material : ndarray of shape (N,) int
        The glass material hit.
    ior_table : ndarray of shape (M,)
        Index of refraction of every material (0 for opaque ones).

    Returns
    -------
    eta : ndarray of shape (N,)
        ``η_1 / η_2``: the index the ray leaves over the index it enters.
    after : ndarray of shape (N,) int
        The medium after transmission (reflected rays keep ``medium``).
    """
    leaving = medium == material
    n_from = np.where(medium >= 0, ior_table[np.maximum(medium, 0)], 1.0)
    n_to = np.where(leaving, 1.0, ior_table[material])
    return n_from / n_to, np.where(leaving, AIR, material)
