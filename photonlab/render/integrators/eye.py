"""Eye rays to the first diffuse surface: what the photon-mapping integrators share.

Eye rays leave the camera (more of them on object edges), follow mirrors and glass to
diffuse surfaces (:mod:`photonlab.render.specular`), and bring back the emission of the
lights they see; the outlines of lights get more samples for their emission.
"""

import numpy as np

from ..camera import adaptive_camera_rays, camera_rays
from ..specular import trace_to_diffuse


def see_diffuse(scene, s, acc, rng):
    """The diffuse hits of a task's eye rays, and the emission they saw on the way.

    Parameters
    ----------
    scene : Scene
    s : RenderSettings
    acc : photonlab.render.integrators.base.Accumulator
    rng : numpy.random.Generator

    Returns
    -------
    hits : photonlab.render.specular.DiffuseHits
    emission : tuple of (pixel, radiance, specular depth, seen-the-sky) arrays
    pixel_samples : ndarray of shape (len(hits),) int
        The eye samples of each hit's pixel (``spp``, or ``edge_spp`` on an edge).
    """
    task = acc.task
    origin, direction, pixel, weight = acc.timed("camera", adaptive_camera_rays, scene, s.width, s.height, s.spp,
                                                 s.edge_spp, rng, (task.start, task.stop))
    throughput = np.repeat(weight[:, None], 3, axis=1)
    hits, emission = acc.timed("specular", trace_to_diffuse, scene, origin, direction, throughput, pixel, rng,
                               s.max_specular)
    emission = acc.timed("specular", supersample_light_edges, scene, s, rng, pixel, emission)
    offset = task.start * s.width
    samples = np.bincount(pixel - offset, minlength=acc.n_pix)
    return hits, emission, samples.take(hits.pixel - offset)


def _grow(mask, outside=False):
    """Each pixel or any of its eight neighbours in ``mask``: a dilation by a 3 × 3 square.

    Parameters
    ----------
    mask : ndarray of shape (h, w), bool
    outside : bool
        What the pixels beyond the image's border count as.

    Returns
    -------
    ndarray of shape (h, w), bool

    Notes
    -----
    ``~_grow(~m, outside=False)`` is the erosion of ``m`` with the outside counted as set
    (``scipy.ndimage.binary_erosion(m, np.ones((3, 3)), border_value=1)``). Nine shifted ORs
    of a padded copy: importing ``scipy.ndimage`` for this cost every worker 0.4 s.
    """
    h, w = mask.shape
    padded = np.pad(mask, 1, constant_values=outside)
    out = np.zeros_like(mask)
    for dy in range(3):
        for dx in range(3):
            out |= padded[dy:dy + h, dx:dx + w]
    return out


def supersample_light_edges(scene, s, rng, pixel, emission, samples=256):
    """Re-sample the emission of pixels that see a light in only some of their samples.

    A light source is hundreds of times brighter than what it lights, so the few pixels on
    its outline (and on its reflections) carry a large share of the image's radiance; with a
    handful of samples per pixel their coverage, and the image's mean, would be noisy.
    These pixels get ``samples`` eye rays more, for the emission only. The sky is as bright
    as what it lights, so its outline is left to the ordinary edge sampling.
    """
    em_pix, em_rad, em_depth, em_sky = emission
    lamp = ~em_sky
    if not lamp.any():
        return emission
    # A light pixel is one whose every sample sees the light: weights summing to one.
    counts = np.bincount(em_pix[lamp], minlength=s.width * s.height)
    samples_in = np.bincount(pixel, minlength=s.width * s.height)
    covered = counts >= np.maximum(samples_in, 1)
    counts = counts.reshape(s.height, s.width)
    covered = covered.reshape(s.height, s.width)
    # The outline: pixels next to a light pixel that are not deep inside one (a sliver of
    # the light may fall between all of a pixel's samples).
    near = _grow(counts > 0)
    inside = ~_grow(~covered, outside=False)
    band = np.zeros(s.width * s.height, dtype=bool)
    band[np.unique(pixel)] = True
    edge = np.flatnonzero((near & ~inside).ravel() & band)
    if len(edge) == 0:
        return emission
    o, d, pix = camera_rays(scene.camera, s.width, s.height, samples, rng, pixels=edge)
    _, (p2, r2, d2, s2) = trace_to_diffuse(scene, o, d, np.full((len(o), 3), 1.0 / samples), pix, rng,
                                           s.max_specular)
    keep = ~np.isin(em_pix, edge)
    return (np.concatenate([em_pix[keep], p2]), np.concatenate([em_rad[keep], r2]),
            np.concatenate([em_depth[keep], d2]), np.concatenate([em_sky[keep], s2]))


def normal_face(normal):
    """The face of the cube that each normal points through: six directions, 90° wide.

    Parameters
    ----------
    normal : ndarray of shape (m, 3)
        Unit (or any non-zero) normals.

    Returns
    -------
    face : ndarray of shape (m,) int
        ``2 k`` where the normal's largest component is ``+n_k``, ``2 k + 1`` where it is
        ``-n_k`` (k = 0, 1, 2 for x, y, z).
    """
    axis = np.abs(normal).argmax(axis=1)
    negative = np.take_along_axis(normal, axis[:, None], axis=1)[:, 0] < 0
    return 2 * axis + negative


def shading_groups(hits, rng, width=None, specular_block=1):
    """Group a pixel's samples by the surface they land on, the way it faces, and the
    specular bounces before it.

    The indirect irradiance, interpolated by the irradiance cache, changes over lengths of
    the records' spacing, far more than a pixel's footprint; the pixel's samples are there
    to resolve edges and shadows. So, as multisample antialiasing shades once per pixel and
    surface, the indirect term is computed once per group, at a member chosen uniformly at
    random, and shared by the group:

        L_i = ρ_i / π · E(x_r),   r uniform in the group g of sample i,

    whose expectation over r is ρ / π times the group's mean E(x_j), the same as computing
    E at every sample (ρ is one surface's, so the same for the group: an object has one
    material).

    A group is one object, not one triangle: the shading rate is then set by the pixels,
    not by the mesh. A pixel of the fractal Box's crumpled walls shows dozens of triangles
    at 64 × 64, and shading each of them made 16 times as many irradiance cache records
    (93 614 against 5 789) and took 8 times as long. But samples whose normals point
    different ways see different halves of the room, so a group holds only normals through
    one face of the cube (:func:`normal_face`): the two sides of a thin fold, or a facet
    turned to the ceiling among facets turned to the camera, are not shared (they were: a
    few pixels along the fractal ceiling's front edge took the dark inside of a fold for
    all their samples).
    Samples seen through mirrors or glass are grouped by their number of specular bounces
    as well: a pixel seen through the glass ball reaches the floor along its reflected and
    its refracted branches, and those do not share. They are grouped over blocks of
    ``specular_block × specular_block`` pixels instead of single pixels (given the image's
    ``width``): a curved mirror shows the room shrunk, so a pixel's samples there land far
    apart, each in need of an irradiance cache record of its own, while the indirect light
    they read changes over lengths of the records' spacing (the Box at 512 × 512 with
    blocks of 2 × 2: 10 % fewer records, the same error against the reference at 256 × 256).
    The expectation over the representative is then the block's mean irradiance: a
    blur over the block, on one surface, of the indirect light seen in mirrors and glass.
    (The caustic estimate, which changes with the k photons nearest to each sample, is
    shared only by a group that lies well inside its disc: :func:`group_spread`,
    ``PhotonMapping._caustics``.)

    Parameters
    ----------
    hits : photonlab.render.specular.DiffuseHits
        ``m`` samples, with their ``pixel``, ``surface``, ``normal`` and
        ``specular_depth``; a sample whose surface is unknown (``-1``) stays alone.
    rng : numpy.random.Generator
        Picks each group's representative.
    width : int, optional
        The image's width: ``hits.pixel`` is ``y · width + x``. Needed for
        ``specular_block``.
    specular_block : int
        Samples after one or more specular bounces are grouped per block of this many
        pixels on a side; 1 groups them per pixel.

    Returns
    -------
    representative : ndarray of shape (g,) int
        One row of ``hits`` per group.
    group : ndarray of shape (m,) int
        Each sample's group: ``values[group]`` shares the representatives' values out.
    """
    m = len(hits)
    alone = hits.surface < 0
    depths = int(hits.specular_depth.max(initial=0)) + 1
    surfaces = 6 * (int(hits.surface.max(initial=0)) + 1)
    side = normal_face(hits.normal)
    pixel = hits.pixel.astype(np.int64)
    if specular_block > 1:
        if width is None:
            raise ValueError("shading_groups: specular_block needs the image's width")
        # A block is named by its top-left pixel.
        y, x = np.divmod(pixel, width)
        block = (y - y % specular_block) * width + (x - x % specular_block)
        pixel = np.where(hits.specular_depth > 0, block, pixel)
    if (int(pixel.max(initial=0)) + 1) * depths * surfaces < 2**62:
        key = (pixel * depths + hits.specular_depth) * surfaces + 6 * hits.surface + side
    else:  # too many combinations for one 64-bit number: rank the quadruples instead
        key = np.unique(np.column_stack([pixel, hits.specular_depth, hits.surface, side]), axis=0,
                        return_inverse=True)[1].ravel()
    key[alone] = -1 - np.arange(int(alone.sum()))
    # The first of each key in a random order is a uniformly chosen member.
    shuffled = rng.permutation(m)
    _, first, group = np.unique(key[shuffled], return_index=True, return_inverse=True)
    out = np.empty(m, dtype=np.intp)
    out[shuffled] = group
    return shuffled[first], out


def group_spread(point, normal, representative, group):
    """How far each group's samples lie from its representative, and how far they turn.

    Parameters
    ----------
    point, normal : ndarray of shape (m, 3)
        The samples' points and unit normals.
    representative, group : ndarray of shape (g,) and (m,) int
        :func:`shading_groups` of the samples.

    Returns
    -------
    extent : ndarray of shape (g,)
        ``max |x_i − x_r|`` over the members i of each group (0 for a group of one).
    cosine : ndarray of shape (g,)
        ``min n_i · n_r`` over the members (1 for a group of one): the cosine of the
        largest angle between a member's normal and the representative's.
    """
    offset = point - point.take(representative, axis=0).take(group, axis=0)
    extent2 = np.zeros(len(representative))
    np.maximum.at(extent2, group, np.einsum("ij,ij->i", offset, offset))
    cosine = np.ones(len(representative))
    turn = np.einsum("ij,ij->i", normal, normal.take(representative, axis=0).take(group, axis=0))
    np.minimum.at(cosine, group, turn)
    return np.sqrt(extent2), cosine
