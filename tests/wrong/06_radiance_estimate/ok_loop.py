"""Correct, written differently: one query point at a time, filtering before summing."""
import numpy as np

EXPECT = {}


def radiance_estimate(photon_map, position, normal, diffuse, k=50, max_radius=np.inf, filter="none", cone_k=1.0):
    out = np.zeros((len(position), 3))
    dist2, index = photon_map.nearest(position, k, max_radius)
    for i in range(len(position)):
        ok = index[i] >= 0
        if not ok.any():
            continue
        d2, idx = dist2[i][ok], index[i][ok]
        r2 = d2.max() if ok.all() or not np.isfinite(max_radius) else max_radius**2
        front = photon_map.direction[idx] @ normal[i] < 0
        if photon_map.normal is not None:
            offset = photon_map.position[idx] - position[i]
            front &= (photon_map.normal[idx] @ normal[i] > 0.9) & (
                np.abs(offset @ normal[i]) <= 0.1 * np.linalg.norm(offset, axis=1))
        s = np.sqrt(d2 / r2)
        if filter == "cone":
            w = np.clip(1 - s / cone_k, 0, None) / (1 - 2 / (3 * cone_k))
        elif filter == "gaussian":
            b = 1.953
            mean = 1 - (1 - (2 / b) * (1 - np.exp(-b / 2))) / (1 - np.exp(-b))
            w = (1 - (1 - np.exp(-b * s**2 / 2)) / (1 - np.exp(-b))) / mean
        else:
            w = np.ones_like(s)
        flux = ((w * front)[:, None] * photon_map.power[idx]).sum(axis=0)
        out[i] = diffuse[i] / np.pi * flux / (np.pi * r2)
    return out
