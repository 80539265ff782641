"""Benchmarks of the closest-hit kernels: brute force on the Cornell box, the BVH on meshes.

The functions here build their own test geometry, time the queries and *return* the
numbers (lists of dicts), so that a notebook, a test or the command line can decide how to
show them. Set ``OPENBLAS_NUM_THREADS=1`` before starting Python to measure one core:
the brute-force kernel spends a third of its time in small matrix products.

Run ``python -m photonlab.geometry.bench_accel`` for a printed summary.
"""

from __future__ import annotations

import time

import numpy as np

from .bvh import BVH
from .triangles import TriangleSet

__all__ = [
    "cornell_box_triangles",
    "heightfield_mesh",
    "rays_at_mesh",
    "bench_triangle_set",
    "bench_bvh_scaling",
    "bvh_cost_growth",
    "bench_crossover",
    "bench_batch_sizes",
    "sphere_mesh",
]

# The Cornell box (Cornell University Program of Computer Graphics data, millimetres): the
# five walls, the two blocks and the light, 16 quads. Each quad (a, b, c, d) is split into
# the triangles (a, b, c) and (a, c, d), 32 triangles in all.
_CORNELL_QUADS = (
    ((552.8, 0, 0), (0, 0, 0), (0, 0, 559.2), (549.6, 0, 559.2)),                   # floor
    ((556, 548.8, 0), (556, 548.8, 559.2), (0, 548.8, 559.2), (0, 548.8, 0)),       # ceiling
    ((549.6, 0, 559.2), (0, 0, 559.2), (0, 548.8, 559.2), (556, 548.8, 559.2)),     # back
    ((0, 0, 559.2), (0, 0, 0), (0, 548.8, 0), (0, 548.8, 559.2)),                   # green
    ((552.8, 0, 0), (549.6, 0, 559.2), (556, 548.8, 559.2), (556, 548.8, 0)),       # red
    ((130, 165, 65), (82, 165, 225), (240, 165, 272), (290, 165, 114)),             # short block
    ((290, 0, 114), (290, 165, 114), (240, 165, 272), (240, 0, 272)),
    ((130, 0, 65), (130, 165, 65), (290, 165, 114), (290, 0, 114)),
    ((82, 0, 225), (82, 165, 225), (130, 165, 65), (130, 0, 65)),
    ((240, 0, 272), (240, 165, 272), (82, 165, 225), (82, 0, 225)),
    ((423, 330, 247), (265, 330, 296), (314, 330, 456), (472, 330, 406)),           # tall block
    ((423, 0, 247), (423, 330, 247), (472, 330, 406), (472, 0, 406)),
    ((472, 0, 406), (472, 330, 406), (314, 330, 456), (314, 0, 456)),
    ((314, 0, 456), (314, 330, 456), (265, 330, 296), (265, 0, 296)),
    ((265, 0, 296), (265, 330, 296), (423, 330, 247), (423, 0, 247)),
    ((343, 548.7, 227), (343, 548.7, 332), (213, 548.7, 332), (213, 548.7, 227)),   # light
)


def cornell_box_triangles():
    """The 32 triangles of the Cornell box.

    Returns
    -------
    v0, v1, v2 : ndarray, shape (32, 3), float64
        Triangle corners in millimetres.
    """
    q = np.array(_CORNELL_QUADS, dtype=np.float64)  # (16, 4, 3)
    v0 = np.repeat(q[:, 0], 2, axis=0)
    v1 = np.stack([q[:, 1], q[:, 2]], axis=1).reshape(-1, 3)
    v2 = np.stack([q[:, 2], q[:, 3]], axis=1).reshape(-1, 3)
    return v0, v1, v2


def heightfield_mesh(n_triangles, seed=0, amplitude=0.05):
    """A bumpy square terrain of about ``n_triangles`` triangles over ``[0, 1]²``.

    A regular ``m x m`` grid of quads (``2 m² ≈ n_triangles``) whose heights are a smooth
    wave plus random noise: irregular enough to give the BVH real work, and a surface
    that rays from above reliably hit.

    Parameters
    ----------
    n_triangles : int
        Approximate number of triangles.
    seed : int, optional
        Seed of the noise.
    amplitude : float, optional
        Height of the wave; the noise is smaller, and shrinks as the grid gets finer so
        that the surface stays a surface.

    Returns
    -------
    v0, v1, v2 : ndarray, shape (2 m², 3), float64
        Triangle corners.
    """
    m = max(1, int(round(np.sqrt(n_triangles / 2.0))))
    rng = np.random.default_rng(seed)
    x = np.linspace(0.0, 1.0, m + 1)
    X, Y = np.meshgrid(x, x, indexing="ij")
    Z = amplitude * np.sin(6 * X) * np.cos(5 * Y) + 0.4 * amplitude * rng.standard_normal(X.shape) / np.sqrt(m)
    P = np.stack([X, Y, Z], axis=-1)
    a, b = P[:-1, :-1].reshape(-1, 3), P[1:, :-1].reshape(-1, 3)
    c, d = P[1:, 1:].reshape(-1, 3), P[:-1, 1:].reshape(-1, 3)
    return np.concatenate([a, a]), np.concatenate([b, c]), np.concatenate([c, d])


def rays_at_mesh(v0, v1, v2, n_rays, seed=1):
    """Rays from above a mesh's bounding box towards random points of its footprint.

    Parameters
    ----------
    v0, v1, v2 : ndarray, shape (T, 3)
        The mesh (e.g. from :func:`heightfield_mesh`).
    n_rays : int
        Number of rays.
    seed : int, optional

    Returns
    -------
    origin, direction : ndarray, shape (n_rays, 3)
        Origins spread over twice the footprint, up to one box size above it; unit
        directions towards points of the footprint at its lowest height, so most rays hit
        and arrive at all angles down to about 30 degrees of grazing.
    """
    rng = np.random.default_rng(seed)
    allv = np.concatenate([v0, v1, v2])
    lo, hi = allv.min(axis=0), allv.max(axis=0)
    size = float(np.max(hi - lo))
    target = np.empty((n_rays, 3))
    target[:, :2] = rng.uniform(lo[:2], hi[:2], (n_rays, 2))
    target[:, 2] = lo[2]
    centre = (lo + hi) / 2
    origin = np.empty((n_rays, 3))
    origin[:, :2] = centre[:2] + rng.uniform(-1.0, 1.0, (n_rays, 2)) * (hi[:2] - lo[:2])
    origin[:, 2] = hi[2] + size * rng.uniform(0.5, 1.5, n_rays)
    direction = target - origin
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    return origin, direction


def _photon_rays(v0, v1, v2, n_rays, seed):
    """Rays as a photon tracer casts them in a room: from inside, in all directions."""
    rng = np.random.default_rng(seed)
    allv = np.concatenate([v0, v1, v2])
    lo, hi = allv.min(axis=0), allv.max(axis=0)
    margin = 0.02 * (hi - lo)
    origin = rng.uniform(lo + margin, hi - margin, (n_rays, 3))
    direction = rng.standard_normal((n_rays, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    return origin, direction


def _time(fn, repeat):
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return best, out


def bench_triangle_set(n_rays=1_000_000, seed=0, repeat=1):
    """Throughput of brute force on the Cornell box (32 triangles).

    Rays start at random points inside the box and go in uniformly random directions,
    like photon bounces.

    Parameters
    ----------
    n_rays : int, optional
        Rays per query.
    seed : int, optional
    repeat : int, optional
        Number of timed runs; the fastest counts (timings drift on a shared machine).

    Returns
    -------
    dict
        ``triangles``, ``rays``, ``seconds``, ``rays_per_s``, ``seconds_per_ray`` and
        ``hit_fraction`` (the box is open at the front, so some rays escape).
    """
    v0, v1, v2 = cornell_box_triangles()
    ts = TriangleSet(v0, v1, v2)
    o, d = _photon_rays(v0, v1, v2, n_rays, seed)
    ts.intersect(o[:1000], d[:1000])  # warm-up: first-call costs are not throughput
    seconds, (t, idx) = _time(lambda: ts.intersect(o, d), repeat)
    return {
        "triangles": len(ts),
        "rays": n_rays,
        "seconds": seconds,
        "rays_per_s": n_rays / seconds,
        "seconds_per_ray": seconds / n_rays,
        "hit_fraction": float(np.mean(idx >= 0)),
    }


def bench_bvh_scaling(sizes=(1_000, 10_000, 100_000), n_rays=100_000, seed=0, repeat=1):
    """Build time and query throughput of the BVH on heightfield meshes of growing size.

    Parameters
    ----------
    sizes : sequence of int, optional
        Approximate triangle counts (see :func:`heightfield_mesh`).
    n_rays : int, optional
        Rays per query, from :func:`rays_at_mesh`.
    seed : int, optional
    repeat : int, optional
        Number of timed query runs; the fastest counts.

    Returns
    -------
    list of dict
        One per size: ``triangles`` (exact count), ``build_s``, ``rays_per_s``,
        ``seconds_per_ray``, plus ``nodes``, ``depth`` and ``hit_fraction``. If the cost
        per ray grows like ``log(triangles)``, ``seconds_per_ray`` grows by a constant
        step per tenfold size.
    """
    rows = []
    for k, size in enumerate(sizes):
        v0, v1, v2 = heightfield_mesh(size, seed=seed + k)
        start = time.perf_counter()
        bvh = BVH(v0, v1, v2, small=0)
        build = time.perf_counter() - start
        o, d = rays_at_mesh(v0, v1, v2, n_rays, seed=seed + 1000 + k)
        bvh.intersect(o[:1000], d[:1000])
        seconds, (t, idx) = _time(lambda: bvh.intersect(o, d), repeat)
        rows.append({
            "triangles": len(v0),
            "build_s": build,
            "rays_per_s": n_rays / seconds,
            "seconds_per_ray": seconds / n_rays,
            "nodes": len(bvh.node_lo),
            "depth": bvh.depth,
            "hit_fraction": float(np.mean(idx >= 0)),
        })
    return rows


def bvh_cost_growth(small=1_000, large=100_000, n_rays=20_000, rounds=5, seed=0):
    """How much more a closest-hit ray costs on a large mesh than on a small one, timed in turns.

    Both meshes (:func:`heightfield_mesh`) and their rays (:func:`rays_at_mesh`) are made
    first; then each round times one query on the small mesh and one on the large, back to
    back, in CPU seconds. The machine's speed drifts over seconds, by as much as 1.5x on a
    shared one; a ratio of two queries run side by side drifts far less than two timings
    taken one after the other, and the median over rounds drops the rounds that another
    job disturbed.

    Parameters
    ----------
    small, large : int, optional
        Approximate triangle counts.
    n_rays : int, optional
        Rays per query.
    rounds : int, optional
        Timed pairs of queries.
    seed : int, optional

    Returns
    -------
    dict
        ``triangles`` (the two exact counts), ``growth`` (the median over rounds of the
        large mesh's seconds per ray over the small one's), ``log_ratio``
        (``log(T_large) / log(T_small)``: the growth a cost of ``c · log T`` would show),
        ``rounds`` (each round's ratio) and ``seconds_per_ray`` (the two medians).
    """
    cases = []
    for k, size in enumerate((small, large)):
        v0, v1, v2 = heightfield_mesh(size, seed=seed + k)
        bvh = BVH(v0, v1, v2, small=0)
        o, d = rays_at_mesh(v0, v1, v2, n_rays, seed=seed + 1000 + k)
        bvh.intersect(o[:1000], d[:1000])
        cases.append((len(v0), bvh, o, d))
    per_ray = np.empty((rounds, 2))
    for r in range(rounds):
        for k, (_, bvh, o, d) in enumerate(cases):
            start = time.process_time()
            bvh.intersect(o, d)
            per_ray[r, k] = (time.process_time() - start) / n_rays
    ratios = per_ray[:, 1] / per_ray[:, 0]
    t_small, t_large = cases[0][0], cases[1][0]
    return {"triangles": (t_small, t_large), "growth": float(np.median(ratios)),
            "log_ratio": float(np.log(t_large) / np.log(t_small)), "rounds": ratios.tolist(),
            "seconds_per_ray": tuple(float(x) for x in np.median(per_ray, axis=0))}


def sphere_mesh(n_triangles, centre=(0.0, 0.0, 0.0), radius=1.0):
    """A latitude/longitude sphere of about ``n_triangles`` triangles.

    Parameters
    ----------
    n_triangles : int
        Approximate number of triangles (at least 8).
    centre : sequence of 3 floats, optional
    radius : float, optional

    Returns
    -------
    v0, v1, v2 : ndarray, shape (T, 3), float64
        Triangle corners. The rows next to the poles contain zero-area triangles, as a
        real exported mesh often does; they are never hit.
    """
    rings = max(2, int(round(np.sqrt(n_triangles / 4.0))))
    segments = max(3, int(round(n_triangles / (2.0 * rings))))
    theta = np.linspace(0.0, np.pi, rings + 1)
    phi = np.linspace(0.0, 2.0 * np.pi, segments + 1)
    T, F = np.meshgrid(theta, phi, indexing="ij")
    P = np.stack([np.sin(T) * np.cos(F), np.sin(T) * np.sin(F), np.cos(T)], axis=-1)
    P = np.asarray(centre, dtype=np.float64) + radius * P
    a, b = P[:-1, :-1].reshape(-1, 3), P[1:, :-1].reshape(-1, 3)
    c, d = P[1:, 1:].reshape(-1, 3), P[:-1, 1:].reshape(-1, 3)
    return np.concatenate([a, a]), np.concatenate([b, c]), np.concatenate([c, d])


def bench_crossover(sizes=(32, 64, 128, 256, 512, 1024), n_rays=100_000, seed=0, repeat=3):
    """Brute force against the BVH on small scenes, to place the switch-over point.

    Each scene is the Cornell box with a tessellated sphere standing on its floor, the
    sphere making up the rest of the triangle count; the rays are photon-like: from
    inside the box, in all directions.

    Parameters
    ----------
    sizes : sequence of int, optional
        Approximate total triangle counts (the box alone has 32).
    n_rays : int, optional
    seed : int, optional
        Seed of the rays; each size draws its own with ``seed + size``.
    repeat : int, optional
        Number of timed runs; the fastest counts.

    Returns
    -------
    list of dict
        One per size: ``triangles``, ``triangle_set_rays_per_s``, ``bvh_rays_per_s``.
    """
    box = cornell_box_triangles()
    rows = []
    for size in sizes:
        if size > 40:
            sph = sphere_mesh(size - 32, centre=(370.0, 100.0, 170.0), radius=100.0)
            v0, v1, v2 = (np.concatenate([a, b]) for a, b in zip(box, sph))
        else:
            v0, v1, v2 = box
        o, d = _photon_rays(v0, v1, v2, n_rays, seed + size)
        ts = TriangleSet(v0, v1, v2)
        bvh = BVH(v0, v1, v2, small=0)
        ts.intersect(o[:1000], d[:1000])
        bvh.intersect(o[:1000], d[:1000])
        s_ts, _ = _time(lambda: ts.intersect(o, d), repeat)
        s_bvh, _ = _time(lambda: bvh.intersect(o, d), repeat)
        rows.append({
            "triangles": len(v0),
            "triangle_set_rays_per_s": n_rays / s_ts,
            "bvh_rays_per_s": n_rays / s_bvh,
        })
    return rows


def bench_batch_sizes(batch_sizes=(1, 10, 100, 1000, 100_000), n_triangles=100_000, seed=0, repeat=3):
    """Cost per ray of BVH queries against the number of rays per call.

    A photon tracer calls the accelerator once per bounce with all photons still alive;
    Russian roulette makes the late calls small. Small calls pay the traversal's fixed
    cost per step (a few dozen NumPy calls) for few rays, so their cost per ray is higher.

    Parameters
    ----------
    batch_sizes : sequence of int, optional
        Rays per call.
    n_triangles : int, optional
        Size of the heightfield (see :func:`heightfield_mesh`).
    seed : int, optional
        Seed of the heightfield; its rays use ``seed + 1``.
    repeat : int, optional
        Number of timed runs; the fastest counts.

    Returns
    -------
    list of dict
        One per batch size: ``rays``, ``calls`` (small batches are timed over several
        calls, about 1000 rays in all), ``seconds_per_ray``.
    """
    v0, v1, v2 = heightfield_mesh(n_triangles, seed=seed)
    bvh = BVH(v0, v1, v2, small=0)
    n_max = max(max(batch_sizes), 1000)
    o, d = rays_at_mesh(v0, v1, v2, n_max, seed=seed + 1)
    bvh.intersect(o[:100], d[:100])
    rows = []
    for size in batch_sizes:
        calls = max(1, 1000 // size)

        def run():
            for c in range(calls):
                bvh.intersect(o[c * size:(c + 1) * size], d[c * size:(c + 1) * size])

        seconds, _ = _time(run, repeat)
        rows.append({"rays": size, "calls": calls, "seconds_per_ray": seconds / (calls * size)})
    return rows


if __name__ == "__main__":  # pragma: no cover - a convenience for people, not for tests
    r = bench_triangle_set()
    print(f"TriangleSet, Cornell box ({r['triangles']} triangles): "
          f"{r['rays_per_s'] / 1e6:.2f} M rays/s ({r['seconds']:.3f} s for {r['rays']} rays)")
    print(f"{'triangles':>10} {'build s':>8} {'rays/s':>10} {'us/ray':>7} {'depth':>6}")
    for row in bench_bvh_scaling():
        print(f"{row['triangles']:>10} {row['build_s']:>8.3f} {row['rays_per_s']:>10.0f} "
              f"{row['seconds_per_ray'] * 1e6:>7.2f} {row['depth']:>6}")
    print(f"{'rays/call':>10} {'us/ray':>7}")
    for row in bench_batch_sizes():
        print(f"{row['rays']:>10} {row['seconds_per_ray'] * 1e6:>7.2f}")
    print(f"{'triangles':>10} {'brute rays/s':>13} {'bvh rays/s':>11}")
    for row in bench_crossover():
        print(f"{row['triangles']:>10} {row['triangle_set_rays_per_s']:>13.0f} {row['bvh_rays_per_s']:>11.0f}")
