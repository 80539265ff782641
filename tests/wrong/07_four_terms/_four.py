"""Lesson 07's estimators with switches for the typical mistakes (not a submission)."""
import numpy as np


def make(cos_y=True, power=2, stratify=True, use_distance=True, gather_factor=np.pi, gather_uniform=False,
         two_sided=False, swap_lengths=False, rect_area=False, gather_tile=False,
         ceil_strata=False, direct_tile=False):
    def direct_irradiance(point, normal, corner, edge_u, edge_v, radiance, visible, n_samples, rng):
        m, n = len(point), n_samples
        s = int(np.ceil(np.sqrt(n))) if ceil_strata else int(np.sqrt(n))
        u = rng.random((m, n, 2))
        if stratify:
            k = np.arange(n)
            cell = np.stack([k % s, k // s], axis=1).astype(float)
            u = np.where((k < s * s)[None, :, None], (cell[None] + u) / s, u)
        eu, ev = edge_u, edge_v
        if swap_lengths:
            lu, lv = np.linalg.norm(edge_u), np.linalg.norm(edge_v)
            eu, ev = edge_u / lu * lv, edge_v / lv * lu
        y = corner + u[..., :1] * eu + u[..., 1:] * ev                       # (m, n, 3)
        cross = np.cross(edge_u, edge_v)
        area = np.linalg.norm(edge_u) * np.linalg.norm(edge_v) if rect_area else np.linalg.norm(cross)
        if direct_tile:       # the points laid out with np.tile, the samples as if by np.repeat
            point = np.tile(point, (n, 1)).reshape(m, n, 3)
            d = y - point
            point = point[:, 0]
        else:
            d = y - point[:, None, :]
        dist = np.linalg.norm(d, axis=2)
        w = d / dist[..., None]
        cx = np.einsum("mnj,mj->mn", w, normal)
        cy = -(w @ (cross / np.linalg.norm(cross))) if cos_y else np.ones((m, n))
        ok = (cx > 0) & (-(w @ cross) > 0)
        if two_sided:
            cy, ok = np.abs(cy), cx > 0
        vis = np.asarray(visible(np.repeat(point, n, axis=0), w.reshape(-1, 3),
                                 dist.ravel() if use_distance else np.full(m * n, np.inf))).reshape(m, n)
        g = np.where(ok & vis, cx * cy / dist**power, 0.0)
        return area * g.mean(axis=1)[:, None] * radiance

    def final_gather(point, normal, incoming, n_rays, rng):
        from photonlab.stages.sampling import to_world

        m = len(point)
        u, v = rng.random(m * n_rays), rng.random(m * n_rays)
        if gather_uniform:
            z = u
        else:
            z = np.sqrt(1 - u)
        r = np.sqrt(1 - z**2)
        local = np.column_stack([r * np.cos(2 * np.pi * v), r * np.sin(2 * np.pi * v), z])
        d = to_world(local, np.repeat(normal, n_rays, axis=0))
        origin = np.tile(point, (n_rays, 1)) if gather_tile else np.repeat(point, n_rays, axis=0)
        L = np.asarray(incoming(origin, d))
        return gather_factor * L.reshape(m, n_rays, 3).mean(axis=1)

    return direct_irradiance, final_gather
