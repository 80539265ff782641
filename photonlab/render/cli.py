"""``photonlab render``: the command-line face of :func:`photonlab.render.renderer.render`.

Only argparse is imported here; the renderer is imported when the command runs.
"""

import argparse


def _count(text):
    from ..cli import _count as count

    return count(text)


def _positive(text):
    from ..cli import _positive_int

    return _positive_int(text)


def _positive_float(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not value > 0 or value != value:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


TERMS = ("direct", "specular", "caustics", "indirect")


def _terms(text):
    terms = tuple(t.strip() for t in text.split(",") if t.strip())
    bad = [t for t in terms if t not in TERMS]
    if bad or not terms:
        raise argparse.ArgumentTypeError(
            f"unknown term {bad[0]!r}; give a comma-separated list of {', '.join(TERMS)}" if bad
            else f"give a comma-separated list of {', '.join(TERMS)}")
    return terms


def add_scene_options(p):
    """Options that procedural scenes take (``--time 18:00`` for the Mies house)."""
    p.add_argument("--time", help="local time of day for sunlit scenes, HH:MM (mies)")
    p.add_argument("--date", help="date for sunlit scenes, YYYY-MM-DD (mies)")
    p.add_argument("--latitude", type=float, help="latitude in degrees for sunlit scenes (mies)")


def scene_options(args):
    return {k: getattr(args, k) for k in ("time", "date", "latitude") if getattr(args, k, None) is not None}


def register(sub):
    p = sub.add_parser("render", help="render a scene by photon mapping (or path tracing, AO)",
                       description="Render SCENE. With no options, 'photonlab render box' gives the "
                                   "lecture's Box at 512x512 with all four terms.")
    p.add_argument("scene", help="built-in scene name or path to a scene .json")
    p.add_argument("--width", type=_positive, default=512)
    p.add_argument("--height", type=_positive, default=512)
    p.add_argument("--spp", type=_positive, help="samples per pixel (default: ~1M samples per image, 4..64)")
    p.add_argument("--global", dest="n_global", type=_count, help="photons in the global map (default 200000)")
    p.add_argument("--caustic", dest="n_caustic", type=_count, help="photons in the caustics map (default 50000)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--quality", default="default", choices=("draft", "default", "high"))
    p.add_argument("--method", default="photon", choices=("photon", "global", "path", "ao"),
                   help="photon: the four terms; global: the global map's estimate seen directly; "
                        "path: brute-force path tracing; ao: ambient occlusion")
    p.add_argument("--terms", type=_terms, default=TERMS, metavar="LIST",
                   help="comma-separated subset of direct,specular,caustics,indirect (default: all)")
    p.add_argument("--gather-rays", type=_positive, help="final-gathering rays per irradiance record")
    p.add_argument("--no-irradiance-cache", action="store_true",
                   help="final-gather at every eye sample instead of interpolating records")
    p.add_argument("--cache-a", type=_positive_float, help="irradiance cache error bound a (default 0.2)")
    p.add_argument("--no-gradients", action="store_true",
                   help="interpolate the irradiance cache without Ward and Heckbert's gradients")
    p.add_argument("--cache-points", metavar="FILE.npy",
                   help="save the irradiance cache's record positions (n, 3)")
    p.add_argument("--ao-rays", type=_positive)
    p.add_argument("--ao-distance", type=_positive_float, help="AO ray length, as a fraction of the scene size")
    p.add_argument("--workers", type=_positive, help="worker processes (default: 2, the cores here)")
    p.add_argument("--out", metavar="IMG.png", help="tone-mapped sRGB image (default: SCENE.png)")
    p.add_argument("--hdr", metavar="IMG.npy", help="float32 (H, W, 3) linear radiance")
    p.add_argument("--exposure", type=_positive_float, help="radiance multiplier for the PNG (default: automatic)")
    p.add_argument("--save-terms", action="store_true", help="also write each term as SCENE_<term>.png")
    p.add_argument("--quiet", action="store_true")
    add_scene_options(p)
    p.set_defaults(func=_cmd_render)


def _cmd_render(args):
    import time
    from pathlib import Path

    import numpy as np

    from ..scenes import load_scene
    from .renderer import settings_for
    from .renderer import render
    from .tonemap import auto_exposure, save_png

    scene = load_scene(args.scene, **scene_options(args))
    settings = settings_for(
        args.quality, width=args.width, height=args.height, spp=args.spp, n_global=args.n_global,
        n_caustic=args.n_caustic, seed=args.seed, method=args.method, terms=args.terms,
        gather_rays=args.gather_rays, irradiance_cache=False if args.no_irradiance_cache else None,
        cache_a=args.cache_a, cache_gradients=False if args.no_gradients else None, ao_rays=args.ao_rays, ao_distance=args.ao_distance, workers=args.workers)
    t0 = time.perf_counter()
    result = render(scene, settings, progress=not args.quiet)
    out = args.out or f"{scene.name}.png"
    exposure = args.exposure or auto_exposure(result.image)
    save_png(out, result.image, exposure)
    written = [out]
    if args.hdr:
        Path(args.hdr).parent.mkdir(parents=True, exist_ok=True)
        np.save(args.hdr, result.image.astype(np.float32))
        written.append(args.hdr)
    if args.save_terms:
        stem = Path(out).with_suffix("")
        for name, img in result.terms.items():
            path = f"{stem}_{name}.png"
            save_png(path, img, exposure)
            written.append(path)
    if args.cache_points:
        Path(args.cache_points).parent.mkdir(parents=True, exist_ok=True)
        np.save(args.cache_points, result.cache_points)
        written.append(args.cache_points)
    s = result.settings
    print(f"rendered {scene.name} {s.width}x{s.height}, {s.spp} spp, method {s.method}, "
          f"terms {','.join(s.terms)} in {time.perf_counter() - t0:.1f} s")
    for name, sec in result.timings.items():
        print(f"  {name:16s} {sec:7.2f} s")
    if len(result.cache_points):
        print(f"  irradiance cache: {len(result.cache_points)} records")
    print("wrote " + ", ".join(written))
    return 0
