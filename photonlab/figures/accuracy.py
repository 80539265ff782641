"""How close the figures' Cornell box is to converged path tracing: no blotches, no banding.

    python -m photonlab.figures.accuracy [--seed 1] [--save FILE.npy] [--image FILE.npy]

renders the default Cornell box at 256² (the renderer's default eye samples, 16 per pixel
and 64 on edges, with the figures' indirect light, :data:`.renders.INDIRECT`) and compares
it with the path-traced reference ``tests/data/cornell_path_256.npz`` (:mod:`.reference`):
two independent path tracers, photonlab's own with 9 424 paths per pixel and Mitsuba 3's
with 16 384 (the file records how many), combined block by block by the inverse of their
noise, which is measured (per 8 × 8 block, worst 0.39 %, median 0.07 %). The two agree
block by block within that noise (``tests/test_accuracy_tool.py``). It prints

- the mean error: the image's mean radiance against the reference's;
- per 8 × 8 block (RGB summed): the worst error, the 99th percentile and the median, and
  where the worst block is, with the reference's own noise there. The blocks that see the
  light are left out (as in ``tests/test_against_path_tracing.py``): pixel coverage of a
  source hundreds of times brighter than the walls decides them, in both images.

It exits with status 1 when the mean is off by :data:`MEAN_BOUND` or more, or a block by
:data:`BLOCK_BOUND` or more (issue 14's bounds); ``tests/test_against_path_tracing.py``
runs the same check under ``-m slow``. ``--image`` compares a saved render instead.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

SIZE = 256
BLOCK = 8
MEAN_BOUND = 0.01
BLOCK_BOUND = 0.04


def reference_file(scene="cornell", size=SIZE):
    """Where the committed reference of ``scene`` at ``size``² is."""
    return Path(__file__).resolve().parents[2] / "tests" / "data" / f"{scene}_path_{size}.npz"


def load_reference(scene="cornell", size=SIZE):
    """``image (S, S, 3)``, ``light (S, S) bool``, ``block_noise (S/8, S/8)``, ``spp`` and
    ``mitsuba_spp`` (0 where Mitsuba's paths are not in it) of the reference (:mod:`.reference`)."""
    with np.load(reference_file(scene, size)) as f:
        ref = {k: f[k] for k in ("image", "light", "block_noise", "spp")}
        ref["mitsuba_spp"] = int(f["mitsuba_spp"]) if "mitsuba_spp" in f.files else 0
    return ref


def block_means(img, block=BLOCK):
    """Per-block means (summed over RGB) of an (S, S, 3) image: shape (S/block, S/block)."""
    g = img.shape[0] // block
    return img[: g * block, : g * block].reshape(g, block, g, block, -1).mean(axis=(1, 3)).sum(axis=-1)


def compare(image, ref, light, ref_noise=None, block=BLOCK):
    """The mean error and the block errors of ``image`` against the reference.

    Parameters
    ----------
    image, ref : ndarray of shape (S, S, 3)
    light : ndarray of shape (S, S) bool
        Pixels that see a light source; their blocks are left out of the block errors.
    ref_noise : ndarray of shape (S/block, S/block), optional
        The reference's relative standard error per block.

    Returns
    -------
    dict
        ``mean_error`` (image mean / reference mean − 1), ``worst``, ``p99``, ``median``
        (absolute relative block errors), ``worst_block`` ((row, column) of blocks),
        ``worst_signed``, ``ref_noise_there``, ``ref_noise_median``, ``ref_noise_worst``,
        ``blocks`` (how many were compared) and ``errors`` (the signed block errors, NaN
        where left out).
    """
    g = image.shape[0] // block
    sees = light.reshape(g, block, g, block).any(axis=(1, 3))
    err = block_means(image, block) / block_means(ref, block) - 1
    err = np.where(sees, np.nan, err)
    a = np.abs(err[~sees])
    worst = np.unravel_index(np.nanargmax(np.abs(err)), err.shape)
    out = {"mean_error": float(image.mean() / ref.mean() - 1), "worst": float(a.max()),
           "p99": float(np.percentile(a, 99)), "median": float(np.median(a)),
           "worst_block": tuple(int(i) for i in worst), "worst_signed": float(err[worst]),
           "blocks": int(a.size), "errors": err}
    if ref_noise is not None:
        out.update(ref_noise_there=float(ref_noise[worst]), ref_noise_median=float(np.median(ref_noise[~sees])),
                   ref_noise_worst=float(ref_noise[~sees].max()))
    return out


def render_cornell(size=SIZE, seed=1, progress=False):
    """The default Cornell box at ``size``² with the figures' indirect light: linear radiance."""
    from ..render.renderer import render, settings_for
    from .renders import INDIRECT

    settings = settings_for("default", width=size, height=size, seed=seed, **{**INDIRECT, "n_caustic": 0})
    return render("cornell", settings, progress=progress).image


def check(image=None, seed=1):
    """:func:`compare` of the Cornell box (rendered now unless ``image`` is given) with the
    committed reference, and whether it is within the issue's bounds (``passed``)."""
    ref = load_reference()
    image = render_cornell(seed=seed) if image is None else image
    r = compare(image, ref["image"], ref["light"], ref["block_noise"])
    r["passed"] = abs(r["mean_error"]) < MEAN_BOUND and r["worst"] < BLOCK_BOUND
    r["reference_spp"] = int(ref["spp"])
    r["reference_mitsuba_spp"] = ref["mitsuba_spp"]
    return r


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--save", metavar="FILE.npy", help="also save the rendered image (linear radiance)")
    p.add_argument("--image", metavar="FILE.npy", help="compare this saved 256² render instead of rendering")
    args = p.parse_args(argv)
    t0 = time.perf_counter()
    image = np.load(args.image) if args.image else render_cornell(seed=args.seed, progress=True)
    seconds = time.perf_counter() - t0
    if args.save:
        np.save(args.save, image)
    r = check(image)
    made = f"read from {args.image}" if args.image else f"rendered in {seconds:.0f} s (seed {args.seed})"
    paths = f"{r['reference_spp']} paths per pixel"
    if r["reference_mitsuba_spp"]:
        paths = f"{r['reference_spp']} photonlab and {r['reference_mitsuba_spp']} Mitsuba paths per pixel"
    print(f"Cornell box at {SIZE}², {made}; reference: {paths}")
    print(f"mean radiance: {r['mean_error']:+.2%} (bound ±{MEAN_BOUND:.0%})")
    print(f"{BLOCK}×{BLOCK} blocks ({r['blocks']} compared, those that see the light left out): worst "
          f"{r['worst']:.2%} at block {r['worst_block']} ({r['worst_signed']:+.2%}; the reference's own noise "
          f"there {r['ref_noise_there']:.2%}), 99th percentile {r['p99']:.2%}, median {r['median']:.2%} "
          f"(bound {BLOCK_BOUND:.0%})")
    print(f"reference noise per block: median {r['ref_noise_median']:.2%}, worst {r['ref_noise_worst']:.2%}")
    print("within the bounds" if r["passed"] else "OUTSIDE the bounds")
    return 0 if r["passed"] else 1


if __name__ == "__main__":
    raise SystemExit(main())
