"""How close the default photon-mapped Cornell box is to converged path tracing.

    python -m photonlab.figures.accuracy [--size 256] [--scene cornell] [--seed 1]

renders the scene with the default settings at ``size``² and compares it with the
path-traced reference of ``tests/data/<scene>_path_64.npz`` (4096 samples per pixel at
64², about 1 % noise per 8 × 8 block of it). It prints

- the ratio of the mean radiances (the image mean does not depend on the resolution; the
  reference's mean is known to about 0.15 %);
- block by block, at every block size the reference resolves: a block of ``b × b`` pixels
  of the render covers ``b·64/size`` reference pixels per side, and the reference's own
  noise in it is about ``1 % · 8 / (b·64/size)`` (it halves when the side doubles). Blocks
  that see the light (directly or in a mirror) are left out, as in
  ``tests/test_against_path_tracing.py``.

At ``size = 256`` the issue's 8 × 8 blocks are 2 × 2 reference pixels, where the reference
itself is noisy to about 4 %: the numbers for them say how far the two images differ, not
whether the photon map is within 4 % of the truth. The larger blocks are the decisive
measurement.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

REFERENCE_SIZE = 64
#: Noise of the reference per 8 × 8 block of its 64² pixels (tests/data/make_references.py).
REFERENCE_NOISE_8 = 0.01


def reference(scene="cornell"):
    """``(image (64, 64, 3), light (64, 64) bool)`` of the path-traced reference."""
    data = Path(__file__).resolve().parents[2] / "tests" / "data" / f"{scene}_path_64.npz"
    ref = np.load(data)
    return ref["image"], ref["light"]


def block_sums(img, n):
    """Per-block means (summed over RGB) of an (S, S, 3) image on an ``n × n`` grid."""
    s = img.shape[0] // n
    return img[: n * s, : n * s].reshape(n, s, n, s, -1).mean(axis=(1, 3)).sum(axis=-1)


def compare(image, ref, light):
    """Mean ratio and, per block size the reference resolves, the worst and 99th-percentile
    block difference (leaving out blocks that see the light).

    Parameters
    ----------
    image : ndarray of shape (S, S, 3)
        The photon-mapped render (S a multiple of 64).
    ref : ndarray of shape (64, 64, 3)
    light : ndarray of shape (64, 64) bool

    Returns
    -------
    dict
        ``mean_ratio`` and ``blocks``: a list of dicts with ``block_px`` (side in render
        pixels), ``grid``, ``worst``, ``p99``, ``ref_noise`` and ``blocks`` (compared).
    """
    size = image.shape[0]
    out = {"mean_ratio": float(image.mean() / ref.mean()), "blocks": []}
    # The mean over the pixels whose 64² reference pixel does not see the light: the light's
    # own pixels weigh hundreds of times more than the rest and depend on pixel coverage.
    up = np.repeat(np.repeat(light, size // REFERENCE_SIZE, axis=0), size // REFERENCE_SIZE, axis=1)
    out["mean_ratio_without_light"] = float(image[~up].mean() / ref[~light].mean())
    for grid in (32, 16, 8):
        if REFERENCE_SIZE % grid:
            continue
        a, b = block_sums(image, grid), block_sums(ref, grid)
        sees = light.reshape(grid, REFERENCE_SIZE // grid, grid, REFERENCE_SIZE // grid).any(axis=(1, 3))
        rel = np.abs(a / b - 1)[~sees]
        ref_px = REFERENCE_SIZE // grid
        out["blocks"].append({"block_px": size // grid, "grid": grid, "worst": float(rel.max()),
                              "p99": float(np.percentile(rel, 99)), "median": float(np.median(rel)),
                              "ref_noise": REFERENCE_NOISE_8 * 8 / ref_px, "blocks": int(rel.size)})
    return out


def main(argv=None):
    from ..render.renderer import render, settings_for

    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scene", default="cornell", choices=("cornell", "box"))
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--save", metavar="FILE.npy", help="also save the rendered image (linear radiance)")
    args = p.parse_args(argv)
    if args.size % REFERENCE_SIZE:
        p.error(f"--size must be a multiple of {REFERENCE_SIZE}")
    t0 = time.perf_counter()
    image = render(args.scene, settings_for("default", width=args.size, height=args.size, seed=args.seed)).image
    seconds = time.perf_counter() - t0
    if args.save:
        np.save(args.save, image)
    ref, light = reference(args.scene)
    r = compare(image, ref, light)
    print(f"{args.scene} at {args.size}² (default settings, seed {args.seed}), rendered in {seconds:.1f} s")
    print(f"mean radiance, photon map / path tracing: {r['mean_ratio']:.4f} ({r['mean_ratio'] - 1:+.2%}); "
          f"without the pixels that see the light: {r['mean_ratio_without_light']:.4f} "
          f"({r['mean_ratio_without_light'] - 1:+.2%})")
    for b in r["blocks"]:
        print(f"{b['block_px']:3d}×{b['block_px']:<3d} blocks ({b['blocks']:4d} compared): worst {b['worst']:.1%}, "
              f"99th percentile {b['p99']:.1%}, median {b['median']:.1%}; reference noise ≈ {b['ref_noise']:.1%}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
