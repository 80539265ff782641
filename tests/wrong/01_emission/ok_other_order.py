"""Correct, written differently: Gaussian directions for the point light; for the square,
directions first (Malley's method: a uniform disk point lifted to the hemisphere), then
positions, in batches of 777 photons."""
import numpy as np

from photonlab.stages.sampling import to_world

EXPECT = {}


def point_emission(position, flux, n, rng):
    d = rng.standard_normal((n, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    return np.tile(np.asarray(position, float), (n, 1)), d, np.tile(np.asarray(flux, float) / n, (n, 1))


def square_emission(corner, edge_u, edge_v, flux, n, rng):
    normal = np.cross(edge_u, edge_v)
    normal = normal / np.linalg.norm(normal)
    dirs, origins = [], []
    for start in range(0, n, 777):
        m = min(777, n - start)
        r = np.sqrt(rng.random(m))
        phi = 2 * np.pi * rng.random(m)
        x, y = r * np.cos(phi), r * np.sin(phi)
        local = np.stack([x, y, np.sqrt(np.maximum(0, 1 - x * x - y * y))], axis=1)
        dirs.append(to_world(local, np.tile(normal, (m, 1))))
    for start in range(0, n, 777):
        m = min(777, n - start)
        t, s = rng.random(m), rng.random(m)
        origins.append(corner + s[:, None] * edge_u + t[:, None] * edge_v)
    d = np.concatenate(dirs) if dirs else np.zeros((0, 3))
    o = np.concatenate(origins) if origins else np.zeros((0, 3))
    return o, d / np.linalg.norm(d, axis=1, keepdims=True).clip(1e-300), np.tile(np.asarray(flux, float) / n, (n, 1))
