"""The ``photonlab`` command line.

Every subcommand imports what it needs when it runs, so ``photonlab --help`` starts fast.
Errors in the user's input (a bad scene file, a bad option, a broken replacement stage) print
one line naming the problem and exit with status 2; they never print a traceback.
"""

from __future__ import annotations

import argparse
import difflib
import re
import sys
import time
import warnings

# Past these a request is refused before anything is allocated: each is far beyond what the
# course needs and would take gigabytes or hours on a laptop.
MAX_PHOTONS = 20_000_000        # one map: ~100 bytes per photon plus its kd-tree
MAX_SIDE = 8192                 # pixels along one side of an image or a window
MAX_PIXELS = 4096 * 4096        # pixels of one rendered image (float64 per channel and term)
MAX_SAMPLES = 65_536            # samples per pixel, gather rays, AO rays
MAX_EYE_SAMPLES = 2**32         # pixels x samples per pixel: days of work in pure NumPy
MAX_SEED = 2**128 - 1


class _Parser(argparse.ArgumentParser):
    """argparse with "did you mean" for mistyped commands, choices and options."""

    def error(self, message):
        m = re.search(r"invalid choice: '([^']*)' \(choose from (.*)\)", message)
        if m:
            choices = [c.strip().strip("'") for c in m.group(2).split(",")]
            close = difflib.get_close_matches(m.group(1), choices, n=1, cutoff=0.5)
            if close:
                message += f"; did you mean {close[0]!r}?"
        m = re.search(r"unrecognized arguments: (.*)", message)
        if m:
            options = [o for o in self._option_string_actions if o.startswith("--")]
            hints = []
            for word in m.group(1).split():
                if word.startswith("-"):
                    close = difflib.get_close_matches(word.split("=")[0], options, n=1, cutoff=0.6)
                    if close:
                        hints.append(f"did you mean {close[0]} for {word}?")
            if hints:
                message += "; " + "; ".join(hints)
            message += f" (see '{self.prog} --help')"
        super().error(message)


def _int_in(low, high, what):
    """An argparse type: a whole number in [low, high] (``1e6`` and ``200_000`` are fine)."""

    def parse(text):
        try:
            value = int(text.replace("_", ""))
        except ValueError:
            try:
                value = float(text)
            except ValueError:
                raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
            if value != value or not value.is_integer() or abs(value) > 1e30:
                kind = "non-negative" if low == 0 else "positive"
                raise argparse.ArgumentTypeError(f"expected {what}, a {kind} whole number, got {text!r}")
            value = int(value)
        if value < low:
            raise argparse.ArgumentTypeError(
                f"expected {what}, {'a non-negative' if low == 0 else 'a positive'} whole number"
                + (f" (at least {low})" if low > 1 else "") + f", got {text!r}")
        if value > high:
            raise argparse.ArgumentTypeError(f"{text} is too large for {what} (at most {high:,}); "
                                             "that much would not fit in memory or finish")
        return value

    parse.__name__ = what  # argparse names the type in some messages
    return parse


def _count(text):
    return _int_in(0, MAX_PHOTONS, "a number of photons")(text)


def _positive_int(text):
    return _int_in(1, 2**31 - 1, "a positive whole number")(text)


def _goal_list(text):
    """``bench --goals``: issue 15's goal numbers, comma-separated ("1,3")."""
    try:
        goals = tuple(sorted({int(g) for g in text.split(",") if g.strip()}))
    except ValueError:
        goals = ()
    if not goals or not set(goals) <= {1, 2, 3, 4, 5}:
        raise argparse.ArgumentTypeError(f"expected goal numbers 1 to 5, comma-separated (1,3), got {text!r}")
    return goals


_seed = _int_in(0, MAX_SEED, "a seed")
_side = _int_in(1, MAX_SIDE, "a size in pixels")
_samples = _int_in(1, MAX_SAMPLES, "a number of samples")


def default_output(folder, *parts, suffix):
    """A default output path ``folder/part1_part2.suffix`` that does not overwrite anything.

    Files the user did not name go to a folder of their own (``out/``), named after what was
    made, and get ``-2``, ``-3``... rather than replace an earlier run.
    """
    from pathlib import Path

    from .io import safe_name, unused_path

    return unused_path(Path(folder) / ("_".join(safe_name(p) for p in parts if p != "") + suffix))


def add_scene_options(p):
    """Options that procedural scenes take (``--time 18:00`` for the Mies house)."""
    p.add_argument("--time", help="local time of day for sunlit scenes, HH:MM (mies, matterhorn)")
    p.add_argument("--date", help="date for sunlit scenes, YYYY-MM-DD (mies, matterhorn)")
    p.add_argument("--latitude", type=float, help="latitude in degrees for sunlit scenes (mies, matterhorn)")


def scene_options(args):
    return {k: getattr(args, k) for k in ("time", "date", "latitude") if getattr(args, k, None) is not None}


def warn_unused(args, scene_name):
    """Warn about scene options (``--time``...) given for a scene that takes none."""
    given = [f"--{k}" for k in ("time", "date", "latitude") if getattr(args, k, None) is not None]
    if not given:
        return  # without importing the generators, which import every procedural scene
    from .scenes.generators import GENERATED

    if scene_name not in GENERATED:
        warnings.warn(f"{', '.join(given)} ignored: only the sunlit generated scenes (mies, matterhorn) take "
                      f"it, and {scene_name!r} is not one of them", UserWarning, stacklevel=2)


def _cmd_scenes(args):
    from .scenes import builtin_scenes
    from .scenes.generators import GENERATED

    for name in builtin_scenes() + sorted(GENERATED):
        print(name)
    return 0


def _cmd_stages(args):
    import json

    from .stages.registry import STAGES

    records = [r for r in STAGES.values() if args.pass_ in (None, r.pass_)]
    if args.json:
        print(json.dumps([r.as_dict() for r in records], indent=2, ensure_ascii=False))
        return 0
    rows = [("stage", "pass", "lesson", "reference", "slides")]
    rows += [(r.name, r.pass_, r.lesson or "-", r.reference, "; ".join(r.slides)) for r in records]
    widths = [max(len(row[i]) for row in rows) for i in range(4)]
    for row in rows:
        print("  ".join(c.ljust(w) for c, w in zip(row, widths)) + "  " + row[4])
    print("\nreplace one with --use STAGE=FILE.py (photonlab trace / render); photonlab stages --json for more")
    return 0


def _cmd_trace(args):
    from .io import save_photon_maps
    from .pipeline import Pipeline
    from .scenes import load_scene
    from .tracer import trace_photons
    from .io import NPZ_FORMATS, check_output

    out = check_output(args.out, "--out", NPZ_FORMATS) if args.out else None
    if args.scheduler:
        from .cluster import check_scheduler

        check_scheduler(args.scheduler)
        if args.paths:
            warnings.warn("--paths ignored with --scheduler: the chunks record no paths", UserWarning, stacklevel=2)
        if args.workers:
            warnings.warn("--workers ignored with --scheduler: the cluster's workers trace the chunks", UserWarning,
                          stacklevel=2)
    warn_unused(args, args.scene)
    scene = load_scene(args.scene, **scene_options(args))
    pipeline = Pipeline.from_uses(args.use)
    out = out or default_output("out", scene.name, "photons", f"g{args.n_global}", f"c{args.n_caustic}",
                                     f"seed{args.seed}", suffix=".npz")
    t0 = time.perf_counter()
    if args.scheduler:
        from .trace_chunks import trace_photons_chunked

        maps = trace_photons_chunked(scene, args.n_global, args.n_caustic, seed=args.seed, pipeline=pipeline,
                                     chunks=args.chunks, scheduler=args.scheduler, progress=not args.quiet)
    else:
        from .forked import default_workers

        maps = trace_photons(scene, args.n_global, args.n_caustic, rng=args.seed, pipeline=pipeline,
                             progress=not args.quiet, record_paths=args.paths,
                             workers=args.workers or default_workers())
    elapsed = time.perf_counter() - t0
    save_photon_maps(out, maps, scene_source=args.scene, units=scene.units)
    for name, m in (("global", maps.global_map), ("caustic", maps.caustic_map)):
        total = m.power.sum(axis=0) if len(m) else [0, 0, 0]
        print(f"{name:8s} map: {len(m):8d} photons from {m.emitted:8d} emitted, "
              f"total power {total[0]:.4g} {total[1]:.4g} {total[2]:.4g}")
    print(f"traced {maps.bounces} photon bounces in {elapsed:.2f} s; wrote {out}")
    return 0


def _cmd_show(args):
    from .io import HTML_FORMATS, IMAGE_FORMATS, check_output, load_photon_maps

    if args.screenshot:
        check_output(args.screenshot, "--screenshot", IMAGE_FORMATS)
    if args.html and not args.screenshot and (args.width or args.height):
        warnings.warn("--width/--height ignored: the page of --html fills the browser window", UserWarning,
                      stacklevel=2)
    args.width, args.height = args.width or 1024, args.height or 768
    if args.html:
        check_output(args.html, "--html", HTML_FORMATS)
        from .viewer import write_html

        # The page needs no display: read and check the file, then write it.
        load_photon_maps(args.file)
        write_html(args.file, args.html, paths=args.paths, max_photons=min(args.max_photons, 200_000))
        print(f"wrote {args.html}")
        if not args.screenshot:
            return 0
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

    if args.figure:
        from .io import IMAGE_FORMATS, check_output

        check_output(args.figure, "--figure", IMAGE_FORMATS)
        if args.what != "scenes":
            warnings.warn(f"--figure ignored: only 'bench scenes' draws a figure, not 'bench {args.what}'",
                          UserWarning, stacklevel=2)
    return bench.run(args.what, quick=args.quick, figure=args.figure, progress=not args.quiet, goals=args.goals)


def build_parser():
    from . import __version__

    parser = _Parser(
        prog="photonlab",
        description="Learn, teach and experiment with Jensen's two-pass photon mapping.",
        epilog="Exit status: 0 done; 1 the work ran but failed (tests failed, figures failed); "
               "2 bad input (option, scene, file), with a one-line message; 130 interrupted.")
    parser.add_argument("--version", action="version", version=f"photonlab {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    p = sub.add_parser("scenes", help="list the built-in scenes")
    p.set_defaults(func=_cmd_scenes)

    p = sub.add_parser("stages", help="the stages of both passes: name, pass, lesson, reference function, slides")
    p.add_argument("--json", action="store_true",
                   help="print a JSON list of objects (name, pass, lesson, reference as module:function, ...)")
    p.add_argument("--pass", dest="pass_", choices=("tracing", "rendering", "setup"), help="only this pass")
    p.set_defaults(func=_cmd_stages)

    p = sub.add_parser("trace", help="trace photons into a global and a caustics photon map")
    p.add_argument("scene", help="built-in scene name (cornell, box) or path to a scene .json")
    p.add_argument("--global", dest="n_global", type=_count, default=200_000, metavar="N",
                   help="photons in the global map (default: 200000, the lecture's Box)")
    p.add_argument("--caustic", dest="n_caustic", type=_count, default=50_000, metavar="M",
                   help="photons in the caustics map (default: 50000)")
    p.add_argument("--seed", type=_seed, default=0, help="random seed, a non-negative whole number (default: 0)")
    p.add_argument("--out", metavar="FILE.npz",
                   help="output file (default: out/SCENE_photons_gN_cM_seedS.npz, never overwritten)")
    p.add_argument("--use", action="append", default=[], metavar="STAGE=FILE.py",
                   help="replace a stage by the function in FILE.py (repeatable); FILE.py alone "
                        "replaces every stage the file defines")
    p.add_argument("--paths", type=_int_in(0, 100_000, "a number of photon paths"), default=0, metavar="K",
                   help="record the paths of the first K photons of each map, for 'show --paths'")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("--workers", type=_int_in(1, 256, "a number of worker processes"), metavar="W",
                   help="processes on this machine (default: its cores); with two or more the caustic map is "
                        "traced beside the global one, the maps the same bit for bit")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="trace in seeded chunks on a Dask cluster: 'local' (one on this machine) or a "
                        "scheduler's address, tcp://HOST:8786; the maps depend on the seed and --chunks, "
                        'not on the workers (needs pip install "photonlab[dask]")')
    p.add_argument("--chunks", type=_int_in(1, 100_000, "a number of chunks"), default=16, metavar="K",
                   help="with --scheduler: chunks per map, each its own task and stream (default: 16)")
    add_scene_options(p)
    p.set_defaults(func=_cmd_trace)

    p = sub.add_parser("show", help="3D view of the photons of an .npz in their scene (pyvista)")
    p.add_argument("file", metavar="FILE.npz", help="photon maps written by 'photonlab trace --out'")
    p.add_argument("--screenshot", metavar="OUT.png", help="render offscreen to this PNG instead of a window")
    p.add_argument("--html", metavar="OUT.html",
                   help="write an interactive page (drag to turn, wheel to zoom) that works offline")
    p.add_argument("--paths", action="store_true", help="draw the recorded photon paths")
    p.add_argument("--max-photons", type=_int_in(1, MAX_PHOTONS, "a number of photons"), default=200_000,
                   help="photons drawn per map, a fixed subsample of larger maps (default: 200000)")
    p.add_argument("--width", type=_side, default=None, help="window or screenshot width in pixels (default: 1024)")
    p.add_argument("--height", type=_side, default=None, help="window or screenshot height in pixels (default: 768)")
    p.set_defaults(func=_cmd_show)

    p = sub.add_parser("bench", help="benchmarks that print their figures")
    p.add_argument("what", nargs="?", default="goals", choices=["goals", "trace", "scenes", "render", "accel", "knn",
                                                                "dask"],
                   help="what to measure: goals (default: every goal of the performance issue against its "
                        "comparator, the C tracer and Mitsuba 3, one table), trace (photon-bounces/s), scenes "
                        "(cost per photon ray in every lecture scene and against triangle count), render, accel "
                        "(BVH), knn, dask (tracing and class grading on 1, 2 and more Dask workers)")
    p.add_argument("--goals", type=_goal_list, default=(1, 2, 3, 4, 5), metavar="LIST",
                   help="goals: only these, comma-separated (default: 1,2,3,4,5)")
    p.add_argument("--quick", action="store_true", help="fewer repetitions")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress messages")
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
    args, extra = parser.parse_known_args(argv)
    if extra:
        # Report unknown options from the subcommand's parser, which knows its own options
        # and so can suggest the one meant.
        sub = parser._subparsers._group_actions[0].choices.get(getattr(args, "command", None), parser)
        sub.error(f"unrecognized arguments: {' '.join(extra)}")
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    from .errors import PhotonlabError

    def _warn(message, category, filename, lineno, file=None, line=None):
        print(f"photonlab: warning: {message}", file=sys.stderr)

    warnings.showwarning = _warn
    from .allocator import reuse_freed_memory

    reuse_freed_memory()
    try:
        return args.func(args)
    except PhotonlabError as exc:
        print(f"photonlab: error: {exc}", file=sys.stderr)
        return 2
    except MemoryError:
        print("photonlab: error: out of memory; ask for fewer photons, pixels or samples", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("photonlab: interrupted (files being written were left as they were)", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader went away (`photonlab grade ... | head`): stop quietly, as Unix tools do.
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141


if __name__ == "__main__":
    sys.exit(main())
