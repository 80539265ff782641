"""The ``photonlab`` command line.

Every subcommand imports what it needs when it runs, so ``photonlab --help`` starts fast.
Errors in the user's input (a bad scene file, a bad option, a broken replacement stage) print
one line naming the problem and exit with status 2; they never print a traceback.
"""

from __future__ import annotations

import argparse
import sys
import time
import warnings


def _count(text):
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of photons, got {text!r}") from None
    if value != value or value < 0 or not value.is_integer():
        raise argparse.ArgumentTypeError(f"expected a whole, non-negative number of photons, got {text!r}")
    return int(value)


def _positive_int(text):
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive whole number, got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive whole number, got {text!r}")
    return value


def _cmd_scenes(args):
    from .scenes import builtin_scenes
    from .scenes.generators import GENERATED

    for name in builtin_scenes() + sorted(GENERATED):
        print(name)
    return 0


def _cmd_trace(args):
    from .io import save_photon_maps
    from .pipeline import Pipeline
    from .scenes import load_scene
    from .tracer import trace_photons

    from .render.cli import scene_options

    scene = load_scene(args.scene, **scene_options(args))
    pipeline = Pipeline.from_uses(args.use)
    out = args.out or f"{scene.name}_photons.npz"
    t0 = time.perf_counter()
    maps = trace_photons(scene, args.n_global, args.n_caustic, rng=args.seed, pipeline=pipeline,
                         progress=not args.quiet, record_paths=args.paths)
    elapsed = time.perf_counter() - t0
    save_photon_maps(out, maps, scene_source=args.scene, units=scene.units)
    for name, m in (("global", maps.global_map), ("caustic", maps.caustic_map)):
        total = m.power.sum(axis=0) if len(m) else [0, 0, 0]
        print(f"{name:8s} map: {len(m):8d} photons from {m.emitted:8d} emitted, "
              f"total power {total[0]:.4g} {total[1]:.4g} {total[2]:.4g}")
    print(f"traced {maps.bounces} photon bounces in {elapsed:.2f} s; wrote {out}")
    return 0


def _cmd_show(args):
    from .viewer import show_photons

    show_photons(args.file, screenshot=args.screenshot, paths=args.paths,
                 max_photons=args.max_photons, window_size=(args.width, args.height))
    if args.screenshot:
        print(f"wrote {args.screenshot}")
    return 0


def _cmd_bench(args):
    import os

    # One core: BLAS must be pinned before NumPy is first imported.
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
    from . import bench

    return bench.run(args.what, quick=args.quick, figure=args.figure)


def build_parser():
    parser = argparse.ArgumentParser(
        prog="photonlab",
        description="Learn, teach and experiment with Jensen's two-pass photon mapping.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("scenes", help="list the built-in scenes")
    p.set_defaults(func=_cmd_scenes)

    p = sub.add_parser("trace", help="trace photons into a global and a caustics photon map")
    p.add_argument("scene", help="built-in scene name (cornell, box) or path to a scene .json")
    p.add_argument("--global", dest="n_global", type=_count, default=200_000, metavar="N",
                   help="photons in the global map (default: 200000, the lecture's Box)")
    p.add_argument("--caustic", dest="n_caustic", type=_count, default=50_000, metavar="M",
                   help="photons in the caustics map (default: 50000)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    p.add_argument("--out", metavar="FILE.npz", help="output file (default: SCENE_photons.npz)")
    p.add_argument("--use", action="append", default=[], metavar="STAGE=FILE.py",
                   help="replace a stage by the function in FILE.py (repeatable); FILE.py alone "
                        "replaces every stage the file defines")
    p.add_argument("--paths", type=int, default=0, metavar="K",
                   help="record the paths of the first K photons of each map, for 'show --paths'")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    from .render.cli import add_scene_options

    add_scene_options(p)
    p.set_defaults(func=_cmd_trace)

    p = sub.add_parser("show", help="3D view of the photons of an .npz in their scene (pyvista)")
    p.add_argument("file", metavar="FILE.npz")
    p.add_argument("--screenshot", metavar="OUT.png", help="render offscreen to this PNG instead of a window")
    p.add_argument("--paths", action="store_true", help="draw the recorded photon paths")
    p.add_argument("--max-photons", type=_positive_int, default=200_000, help="photons drawn per map")
    p.add_argument("--width", type=_positive_int, default=1024)
    p.add_argument("--height", type=_positive_int, default=768)
    p.set_defaults(func=_cmd_show)

    p = sub.add_parser("bench", help="benchmarks that print their figures")
    p.add_argument("what", choices=["trace", "scenes", "render", "accel", "knn"],
                   help="what to measure: trace (photon-bounces/s), scenes (cost per photon ray in every "
                        "lecture scene and against triangle count), render, accel (BVH), knn")
    p.add_argument("--quick", action="store_true", help="fewer repetitions")
    p.add_argument("--figure", metavar="OUT.png", default=None,
                   help="scenes: also draw the photon cost against triangle count (the Fractal Box slide's "
                        "benchmark figure) to this PNG")
    p.set_defaults(func=_cmd_bench)

    # Subcommands that live beside the code they drive register themselves; each module
    # imports only argparse at this point, so start-up stays fast.
    for module in ("photonlab.grading.cli", "photonlab.render.cli", "photonlab.figures.cli"):
        try:
            register = __import__(module, fromlist=["register"]).register
        except ModuleNotFoundError as exc:
            if exc.name and module.startswith(exc.name):
                continue
            raise
        register(sub)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    from .errors import PhotonlabError

    def _warn(message, category, filename, lineno, file=None, line=None):
        print(f"photonlab: warning: {message}", file=sys.stderr)

    warnings.showwarning = _warn
    try:
        return args.func(args)
    except PhotonlabError as exc:
        print(f"photonlab: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("photonlab: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
