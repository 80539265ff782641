"""A radiance estimate with switches for the typical mistakes (not a submission)."""
import numpy as np

B = 1.953
MEAN = 1 - (1 - (2 / B) * (1 - np.exp(-B / 2))) / (1 - np.exp(-B))


def make(area="pi r2", drop_last=False, facing=True, radiance=True, r_from="rule", cone_norm=True, equal_power=False):
    def radiance_estimate(photon_map, position, normal, diffuse, k=50, max_radius=np.inf, filter="none", cone_k=1.0):
        dist2, index = photon_map.nearest(position, k, max_radius)
        found = index >= 0
        safe = np.where(found, index, 0)
        far = np.where(found, dist2, -np.inf).max(axis=1)
        if drop_last:                             # the k-th photon sets r but is not summed
            found = found.copy()
            found[:, -1] = False
        if r_from == "rule":
            full = (index >= 0)[:, -1]
            r2 = np.where(full | ~np.isfinite(max_radius), far, max_radius**2)
        else:                                     # the farthest photon found, always
            r2 = far
        r2 = np.where(r2 > 0, r2, np.inf)
        use = found
        if facing:
            use = use & (np.einsum("mkj,mj->mk", photon_map.direction[safe], normal) < 0)
        if getattr(photon_map, "normal", None) is not None:       # a scene's map: own surface only
            offset = photon_map.position[safe] - position[:, None, :]
            height = np.einsum("mkj,mj->mk", offset, normal)
            use = use & (np.einsum("mkj,mj->mk", photon_map.normal[safe], normal) > 0.9)
            use = use & (height**2 <= 0.01 * np.einsum("mkj,mkj->mk", offset, offset))
        d2 = np.where(found, dist2, 0.0)
        if filter == "cone":
            w = np.maximum(0, 1 - np.sqrt(d2) / (cone_k * np.sqrt(r2)[:, None]))
            if cone_norm:
                w = w / (1 - 2 / (3 * cone_k))
        elif filter == "gaussian":
            w = (1 - (1 - np.exp(-B * d2 / (2 * r2[:, None]))) / (1 - np.exp(-B))) / MEAN
        else:
            w = np.ones_like(d2)
        power = photon_map.power[safe]
        if equal_power:                           # "every photon carries the same power"
            power = np.broadcast_to(photon_map.power[0], power.shape)
        flux = np.einsum("mk,mkj->mj", w * use, power)
        with np.errstate(divide="ignore", invalid="ignore"):
            denominator = {"pi r2": np.pi * r2, "pi r": np.pi * np.sqrt(r2), "r2": r2}[area]
            e = flux / denominator[:, None]
        e = np.where(np.isfinite(e), e, 0.0)
        return diffuse / np.pi * e if radiance else e

    return radiance_estimate
