"""Regenerate the grader's reference data: ``photonlab/grading/data/reference.npz``.

The pipeline tests compare a student's photons with the reference implementation's in
the same scene. The reference's statistics (where photons land, how many are stored, how
much energy) come from many photons -- ``EXPERIMENTS`` in :mod:`photonlab.grading.scenes`
says how many -- traced once with fixed seeds and stored, so a lesson run traces only the
student's photons. The two-sample tests of :mod:`photonlab.grading.checks` account for the
stored sample's own noise.

Run after any change to the reference stages, the tracer or the Box scene (a graded test
reports stale data by the scene's fingerprint)::

    python -m photonlab.grading.reference_data            # about a minute on 2 cores
    python -m photonlab.grading.reference_data --check    # only say whether it is current
    python -m photonlab.grading.reference_data --render   # only lesson 10's renderings

Lesson 10 also compares a small rendering of the Box from the student's maps with
renderings from the reference's (``data/render_reference.npz``, made by
:func:`photonlab.grading.suites.two_passes.generate_render_reference`). Regenerate it after
a change to the renderer, too.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from . import scenes

COMMAND = "python -m photonlab.grading.reference_data"


def generate(scale=1.0, seed=20240601, progress=print, only=None):
    """Trace every experiment with the reference pipeline.

    Parameters
    ----------
    scale : float
        Multiplies the photon counts (for a quick trial; the stored data uses 1).
    seed : int

    Returns
    -------
    dict of ndarray
        ``"{experiment}/{statistic}"`` arrays, plus each experiment's ``fingerprint``.
    """
    from ..pipeline import Pipeline

    out = {}
    for i, (name, (_, _, n)) in enumerate(scenes.EXPERIMENTS.items()):
        if only is not None and name not in only:
            continue
        t0 = time.perf_counter()
        rng = np.random.default_rng([seed, i])
        stats = scenes.run_experiment(name, Pipeline(), int(n * scale), rng)
        for key, value in stats.items():
            out[f"{name}/{key}"] = np.asarray(value)
        out[f"{name}/fingerprint"] = np.array(scenes.fingerprint(scenes.experiment_scene(name)))
        progress(f"{name}: {int(n * scale)} photons in {time.perf_counter() - t0:.1f} s")
    out["command"] = np.array(COMMAND)
    return out


def is_current():
    """True if the stored data exists and matches the current scenes."""
    from .suites.two_passes import load_render_reference

    if not scenes.DATA.is_file():
        return False
    try:
        for name in scenes.EXPERIMENTS:
            scenes.load_reference(name, scenes.experiment_scene(name))
        load_render_reference()
        from . import render_checks

        render_checks.load()
    except RuntimeError:
        return False
    return True


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m photonlab.grading.reference_data",
                                     description="Regenerate the autograder's reference photon statistics.")
    parser.add_argument("--check", action="store_true", help="only report whether the stored data is current")
    parser.add_argument("--scale", type=float, default=1.0, help="photon counts times this (default 1)")
    parser.add_argument("--out", default=str(scenes.DATA), help=f"output file (default {scenes.DATA})")
    parser.add_argument("--render", action="store_true",
                        help="only regenerate the reference renderings (lesson 10's, and the render checks of 07-09)")
    parser.add_argument("--only", help="comma-separated experiments to regenerate, keeping the others' stored data "
                                       "(and the renderings) as they are")
    args = parser.parse_args(argv)
    if args.check:
        ok = is_current()
        print("reference data is current" if ok else f"reference data is missing or stale; run {COMMAND}")
        return 0 if ok else 1
    from pathlib import Path

    from .suites.two_passes import RENDER_DATA, generate_render_reference

    if args.only:
        only = args.only.split(",")
        unknown = [x for x in only if x not in scenes.EXPERIMENTS]
        if unknown:
            print(f"no experiment {unknown[0]!r}; the experiments are: {', '.join(scenes.EXPERIMENTS)}", file=sys.stderr)
            return 2
        with np.load(args.out, allow_pickle=False) as old:
            data = {k: old[k] for k in old.files if k.split("/", 1)[0] not in only}
        data.update(generate(args.scale, only=only))
        tmp = Path(args.out).with_suffix(".tmp.npz")
        np.savez_compressed(tmp, **data)
        tmp.replace(args.out)
        print(f"wrote {args.out}")
        return 0
    if not args.render:
        data = generate(args.scale)
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(args.out, **data)
        print(f"wrote {args.out}")
    np.savez_compressed(RENDER_DATA, **generate_render_reference())
    print(f"wrote {RENDER_DATA}")
    from . import render_checks

    np.savez_compressed(render_checks.DATA, **render_checks.generate())
    print(f"wrote {render_checks.DATA}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
