"""The pinhole camera: primary rays through the pixels of the image."""

import numpy as np


def camera_rays(camera, width, height, spp, rng, rows=None):
    """Primary rays, ``spp`` per pixel, stratified on a jittered grid inside each pixel.

    Parameters
    ----------
    camera : photonlab.scenes.Camera
    width, height : int
    spp : int
        Samples per pixel; the strata are the nearest square grid, the rest jittered at random.
    rng : numpy.random.Generator
    rows : (int, int), optional
        Only the image rows ``start <= row < stop`` (a band of the image).

    Returns
    -------
    origin, direction : ndarray of shape (height·width·spp, 3)
    pixel : ndarray of shape (height·width·spp,) int
        Row-major pixel index ``row · width + column``, row 0 at the top of the image.
    """
    forward = camera.direction / np.linalg.norm(camera.direction)
    # Right-handed: looking along +z with up +y, image right is -x, so the Cornell box's
    # red wall (x ≈ 550) is on the left of the image.
    right = np.cross(forward, camera.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    half_w = np.tan(np.radians(camera.fov_x_deg) / 2)
    half_h = np.tan(np.radians(camera.fov_y_deg) / 2)
    # Keep square pixels when the image's aspect differs from the film's.
    aspect = width / height
    if aspect > half_w / half_h:
        half_h = half_w / aspect
    else:
        half_w = half_h * aspect

    start, stop = rows if rows is not None else (0, height)
    n_pix = width * (stop - start)
    pixel = np.repeat(np.arange(start * width, stop * width), spp)
    s = int(np.floor(np.sqrt(spp)))
    sample = np.tile(np.arange(spp), n_pix)
    sx, sy = sample % s, (sample // s) % s
    strat = sample < s * s
    jitter = rng.random((len(pixel), 2))
    fx = np.where(strat, (sx + jitter[:, 0]) / s, jitter[:, 0])
    fy = np.where(strat, (sy + jitter[:, 1]) / s, jitter[:, 1])
    col, row = pixel % width, pixel // width
    u = (2 * (col + fx) / width - 1) * half_w
    v = (1 - 2 * (row + fy) / height) * half_h
    direction = forward + u[:, None] * right + v[:, None] * up
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    origin = np.broadcast_to(camera.position, direction.shape).copy()
    return origin, direction, pixel
