"""Ray/sphere intersection against the quadratic solved independently in long double.

The batched test solves the roots only for the rays that can hit (the rest are culled by the
discriminant and by "outside and pointing away"), so the culling is checked over the whole
domain: rays from outside, from inside (a photon in a glass ball), from just off the surface,
pointing towards and away, at scales from millimetres to kilometres, with t_min 0 and > 0.
"""

import numpy as np
import pytest

from photonlab.geometry.spheres import intersect_spheres


def reference(origin, direction, center, radius, t_min):
    o, d = origin.astype(np.longdouble), direction.astype(np.longdouble)
    best_t = np.full(len(o), np.inf)
    best_i = np.full(len(o), -1)
    for s in range(len(radius)):
        oc = o - center[s].astype(np.longdouble)
        a = (d * d).sum(axis=1)
        b = (oc * d).sum(axis=1)
        c = (oc * oc).sum(axis=1) - np.longdouble(radius[s]) ** 2
        disc = b * b - a * c
        root = np.sqrt(np.maximum(disc, 0))
        for t in ((-b - root) / a, (-b + root) / a):
            t = np.where((disc >= 0) & (t > t_min), t, np.inf).astype(float)
            closer = t < best_t
            best_t[closer], best_i[closer] = t[closer], s
    return best_t, best_i


@pytest.mark.parametrize("scale", [1e-3, 1.0, 1e3])
@pytest.mark.parametrize("t_min", [0.0, 1e-9])
def test_spheres_hit_where_the_quadratic_says(scale, t_min):
    rng = np.random.default_rng(int(scale * 1000) + int(t_min > 0))
    n, S = 20000, 4
    center = rng.normal(size=(S, 3)) * scale
    radius = rng.uniform(0.1, 0.8, S) * scale
    origin = rng.normal(size=(n, 3)) * 1.5 * scale
    k = rng.integers(0, S, n)
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    # a third of the origins inside a sphere, a third just off its surface, outward
    where = rng.integers(0, 3, n)
    factor = np.choose(where, [0.5, 1 + 1e-9, 1.0])[:, None]
    placed = where < 2
    origin[placed] = center[k[placed]] + u[placed] * radius[k[placed], None] * factor[placed]
    direction = rng.normal(size=(n, 3)) * rng.choice([0.2, 1.0, 5.0], n)[:, None]
    t, i = intersect_spheres(origin, direction, center, radius, t_min)
    rt, ri = reference(origin, direction, center, radius, t_min)
    # Grazing rays, whose discriminant is within rounding of zero, may go either way.
    oc = origin[:, None, :] - center[None]
    b = np.einsum("nsk,nk->ns", oc, direction)
    a = np.einsum("nk,nk->n", direction, direction)[:, None]
    c = np.einsum("nsk,nsk->ns", oc, oc) - radius ** 2
    near_zero = np.abs(b * b - a * c) <= 1e-9 * (b * b + np.abs(a * c))
    # and roots within rounding of t_min (origins just off a surface, t_min > 0)
    tiny = np.isclose(rt, t_min, rtol=0, atol=1e-6 * scale / np.sqrt(a[:, 0]))
    ok = ~near_zero.any(axis=1) & ~tiny
    assert ok.mean() > 0.75  # the origins exactly on a surface have a root at t ≈ 0 = t_min
    np.testing.assert_array_equal(i[ok], ri[ok])
    hit = ok & np.isfinite(rt)
    assert 0.2 < hit.mean() < 0.9  # both answers occur
    # A root near 0 from just off a surface carries the rounding of |oc|² − r² (ε r²).
    np.testing.assert_allclose(t[hit], rt[hit], rtol=1e-9, atol=1e-12 * scale)
    # From inside, every ray hits; outside and pointing away, none does.
    inside = where == 0
    assert np.isfinite(t[inside & ok]).all()
    away = (c > 0).all(axis=1) & (b > 0).all(axis=1)
    assert away.any() and (i[away] == -1).all()


def test_no_sphere_and_no_ray():
    t, i = intersect_spheres(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((1, 3)), np.ones(1))
    assert t.shape == (0,) and i.shape == (0,)
    t, i = intersect_spheres(np.zeros((3, 3)), np.ones((3, 3)), np.zeros((0, 3)), np.zeros(0))
    assert np.isinf(t).all() and (i == -1).all()
