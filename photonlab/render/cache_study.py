"""Records versus error of the irradiance cache, with and without gradients, on the Box.

``python -m photonlab.render.cache_study`` prints the table of ``docs/architecture.md``:
for each error bound a, the records the cache made and its error in the indirect
irradiance at the points the camera sees directly, against final gathering at every point
(no cache) with the same precomputed irradiance.

- *bias*: mean over the points of ``E_cache − E_gather`` relative to the mean of
  ``E_gather`` (luminance), averaged over independent repeats, with its σ from their
  spread; final gathering at every point is unbiased for the same precomputed map, so this
  is the bias the cache adds;
- *rms*: the root mean square of the relative per-point difference to a reference
  gathered with 4× the rays, minus the reference's own noise in quadrature.
"""

from __future__ import annotations

import argparse

import numpy as np

from ..stages.color import LUMINANCE


def study_points(scene, size, seed):
    """Diffuse points seen directly by the camera, one per pixel of a size × size image."""
    from .camera import camera_rays
    from .specular import trace_to_diffuse

    rng = np.random.default_rng(seed)
    o, d, pix = camera_rays(scene.camera, size, size, 1, rng)
    hits, _ = trace_to_diffuse(scene, o, d, np.ones((len(o), 3)), pix, rng, 8)
    return hits.take(hits.specular_depth == 0)


def cache_irradiance(scene, hits, precomputed, a, gradients, gather_rays, rng):
    """(E (m, 3), records) of the renderer's cache at the points."""
    from .gather import gather_irradiance
    from .irradiance_cache import IrradianceCache, cached_irradiance
    from .renderer import RenderSettings

    s = RenderSettings()
    cache = IrradianceCache(a, s.cache_r_min * scene.scale, s.cache_r_max * scene.scale, gradients=gradients)

    def gather(p, n):
        return gather_irradiance(scene, p, n, precomputed, gather_rays, rng, gradients=gradients)

    e = cached_irradiance(cache, hits.point, hits.normal, gather, rng, 0.05, 64, hits.surface)
    return e, len(cache)




def run(size=48, n_global=200_000, gather_rays=256, bounds=(0.4, 0.2, 0.1, 0.05), repeats=4, seed=0, rms=True,
        modes=(False, True)):
    """The table's rows: (a, gradients, records, bias, bias σ, rms); rms is NaN without ``rms``."""
    from ..scenes import load_scene
    from ..tracer import trace_photons
    from .gather import PrecomputedIrradiance, gather_irradiance
    from .renderer import RenderSettings

    scene = load_scene("box")
    s = RenderSettings()
    maps = trace_photons(scene, n_global, 0, rng=seed)
    pre = PrecomputedIrradiance(maps.global_map, s.global_k, s.global_radius * scene.scale, s.precompute_stride,
                                scene=scene, rng=np.random.default_rng(seed + 1))
    hits = study_points(scene, size, seed + 2)
    rng = np.random.default_rng(seed + 3)
    # Reference: 4x the rays at every point, twice, so its own noise is known.
    if rms:
        refs = [gather_irradiance(scene, hits.point, hits.normal, pre, 4 * gather_rays, rng)[0] @ LUMINANCE
                for _ in range(2)]
        ref = 0.5 * (refs[0] + refs[1])
        ref_noise2 = np.mean(((refs[0] - refs[1]) / 2) ** 2)  # variance of the mean of the two
    mean_ref = None
    rows = []
    for a in bounds:
        for grad in modes:
            diffs, rms2, records = [], [], []
            for r in range(repeats):
                rng_r = np.random.default_rng([seed, r, int(a * 1000), grad])
                e, k = cache_irradiance(scene, hits, pre, a, grad, gather_rays, rng_r)
                plain, _ = gather_irradiance(scene, hits.point, hits.normal, pre, gather_rays, rng_r)
                lum = e @ LUMINANCE
                mean_ref = (plain @ LUMINANCE).mean() if mean_ref is None else mean_ref
                diffs.append((lum.mean() - (plain @ LUMINANCE).mean()) / mean_ref)
                rms2.append(max(np.mean((lum - ref) ** 2) - ref_noise2, 0.0) / mean_ref**2 if rms else np.nan)
                records.append(k)
            diffs = np.array(diffs)
            rows.append((a, grad, float(np.mean(records)), float(diffs.mean()),
                         float(diffs.std(ddof=1) / np.sqrt(repeats)) if repeats > 1 else float("nan"),
                         float(np.sqrt(np.mean(rms2)))))
    return rows


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--size", type=int, default=48)
    p.add_argument("--repeats", type=int, default=4)
    p.add_argument("--global", dest="n_global", type=int, default=200_000)
    p.add_argument("--gather-rays", type=int, default=256)
    p.add_argument("--a", type=float, nargs="+", default=[0.4, 0.2, 0.1, 0.05])
    p.add_argument("--no-rms", action="store_true", help="bias only: skip the 4x-rays reference")
    p.add_argument("--only", choices=("gradients", "plain"), help="one interpolation only")
    args = p.parse_args(argv)
    modes = {"gradients": (True,), "plain": (False,), None: (False, True)}[args.only]
    print("| a | gradients | records | bias | bias σ | rms error |")
    print("| --- | --- | --- | --- | --- | --- |")
    for a, grad, k, bias, sigma, rms in run(args.size, args.n_global, args.gather_rays, tuple(args.a),
                                            repeats=args.repeats, rms=not args.no_rms, modes=modes):
        print(f"| {a:g} | {'yes' if grad else 'no'} | {k:.0f} | {bias:+.2%} | {sigma:.2%} | {rms:.2%} |", flush=True)


if __name__ == "__main__":
    main()
