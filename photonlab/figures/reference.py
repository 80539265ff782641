"""A converged path-traced reference image, with its own noise measured.

    python -m photonlab.figures.reference --scene cornell --size 256 --spp 4096 \\
        --out tests/data/cornell_path_256.npz [--shards 2 --shard 0]

traces ``spp`` brute-force paths per pixel (:func:`photonlab.render.path.trace_paths`, the
``path`` integrator's estimator: the same camera rays, the same paths) in passes of
:data:`PASS_SPP` samples and keeps, per pixel, the sum and the sum of squares of the
samples' radiance (RGB summed). From them come the image and the *sample variance* of each
pixel, so the reference's noise is measured, not guessed: the variance of an 8 × 8 block's
mean is ``Σ s²_i / (n · 64²)`` over its 64 pixels, each with ``n`` samples of sample
variance ``s²_i``.

A long render is split into shards (``--shards K --shard i``: passes ``i, i + K, ...``),
each its own process with its own part of the seed's passes, and every pass checkpointed
(``OUT.shard<i>.npz``), so an interrupted shard resumes. When every shard is done,
``--merge`` adds them up into ``OUT``:

- ``image`` (size, size, 3) float32: the mean radiance;
- ``block_noise`` (size/8, size/8) float32: the relative standard error of each 8 × 8
  block's mean (RGB summed);
- ``light`` (size, size) bool: pixels that see a light source (directly, in a mirror or
  through glass);
- ``spp``, ``seed``.

``--combine OURS.npz MITSUBA.npz`` makes the reference from two independent renders of the
same scene: ``OURS`` as above, and ``MITSUBA`` from Mitsuba 3's path tracer
(``python -m photonlab.bench_mitsuba reference --scene cornell``, which keeps each pixel's
variance). Each block of the result is the two blocks' mean weighted by the inverse of their
variances (:func:`combine`), so its noise is below either's; the file also keeps both
renders' block means and noises, and how far apart they are (:func:`agreement`): two
renderers that share no code agreeing block by block within their noise is the check that
neither has a bias of its own.

The committed ``tests/data/cornell_path_256.npz`` was made so (2026-12-20 and -21)::

    python -m photonlab.figures.reference --scene cornell --size 256 --spp 16384 --seed 2025 \
        --shards 2 --shard K --out ours.npz         # K = 0, 1; stopped after 589 passes
    python -m photonlab.figures.reference --spp 16384 --shards 2 --merge --partial --out ours.npz
    python -m photonlab.bench_mitsuba reference --scene cornell --size 256 --spp 16384 \
        --chunks 16 --seed 7000 --out mitsuba.npz   # 27 minutes on two cores
    python -m photonlab.figures.reference --combine ours.npz mitsuba.npz \
        --out tests/data/cornell_path_256.npz
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

#: Samples per pixel of one pass (a checkpoint); bands of rows keep each batch of paths
#: near the path integrator's 131 072.
PASS_SPP = 16
BLOCK = 8


def _band_rows(size, spp, paths=1 << 17):
    rows = max(1, paths // (size * spp))
    return [(a, min(a + rows, size)) for a in range(0, size, rows)]


def trace_pass(scene, size, spp, rng, environment=None):
    """One pass: ``spp`` paths per pixel; per pixel the sum and sum of squares of the
    samples' radiance (RGB summed) and the RGB sum.

    Returns
    -------
    rgb : ndarray of shape (size², 3)
    s1, s2 : ndarray of shape (size²,)
    """
    from ..render.camera import camera_rays
    from ..render.path import trace_paths

    n = size * size
    rgb, s1, s2 = np.zeros((n, 3)), np.zeros(n), np.zeros(n)
    for rows in _band_rows(size, spp):
        origin, direction, pixel = camera_rays(scene.camera, size, size, spp, rng, rows)
        radiance = trace_paths(scene, origin, direction, rng, 64, environment)
        y = radiance.sum(axis=1)
        for c in range(3):
            rgb[:, c] += np.bincount(pixel, radiance[:, c], n)
        s1 += np.bincount(pixel, y, n)
        s2 += np.bincount(pixel, y * y, n)
    return rgb, s1, s2


def block_noise(s1, s2, n, size, block=BLOCK):
    """Relative standard error of every ``block × block`` mean, from per-pixel sums.

    Parameters
    ----------
    s1, s2 : ndarray of shape (size²,)
        Per pixel: the sum and the sum of squares of its ``n`` samples.
    n : int
        Samples per pixel.

    Returns
    -------
    ndarray of shape (size/block, size/block)
    """
    mean = s1 / n
    var = np.maximum(s2 / n - mean * mean, 0.0) * n / (n - 1)       # each pixel's sample variance
    block_mean = _block_sums(mean.reshape(size, size), block) / block ** 2
    block_var = _block_sums((var / n).reshape(size, size), block) / block ** 4
    return np.sqrt(block_var) / np.maximum(block_mean, 1e-300)


def light_mask(scene, size, spp=64, seed=0):
    """Pixels that see a light source, directly or through mirrors and glass."""
    from ..render.camera import camera_rays
    from ..render.specular import trace_to_diffuse

    rng = np.random.default_rng(seed)
    mask = np.zeros(size * size, dtype=bool)
    for rows in _band_rows(size, spp):
        o, d, p = camera_rays(scene.camera, size, size, spp, rng, rows)
        _, (pix, _, _, _) = trace_to_diffuse(scene, o, d, np.ones((len(o), 3)), p, rng)
        mask[pix] = True
    return mask.reshape(size, size)


def shard_path(out, shard):
    out = Path(out)
    return out.with_name(f"{out.stem}.shard{shard}.npz")


def run_shard(scene_name, size, spp, seed, out, shard=0, shards=1, progress=True):
    """Trace this shard's passes (``shard, shard + shards, ...`` of ``spp / PASS_SPP``),
    resuming from its checkpoint, and return the checkpoint's path."""
    from ..geometry import scene_geometry
    from ..io import atomic_write
    from ..render.surfaces import environment_radiance, has_environment
    from ..scenes import load_scene

    scene = load_scene(scene_name)
    scene_geometry(scene)
    env = (lambda d: environment_radiance(scene, d)) if has_environment(scene) else None
    passes = spp // PASS_SPP
    seeds = np.random.SeedSequence(seed).spawn(passes)
    path = shard_path(out, shard)
    mine = list(range(shard, passes, shards))
    n = size * size
    state = {"rgb": np.zeros((n, 3)), "s1": np.zeros(n), "s2": np.zeros(n), "done": np.zeros(0, int)}
    if path.exists():
        with np.load(path) as f:
            state = {k: f[k] for k in state}
    for i in mine:
        if i in state["done"]:
            continue
        t0 = time.process_time()
        rgb, s1, s2 = trace_pass(scene, size, PASS_SPP, np.random.default_rng(seeds[i]), env)
        state = {"rgb": state["rgb"] + rgb, "s1": state["s1"] + s1, "s2": state["s2"] + s2,
                 "done": np.append(state["done"], i)}
        with atomic_write(path) as tmp:
            with open(tmp, "wb") as fh:
                np.savez(fh, **state)
        if progress:
            print(f"shard {shard}: pass {i} ({len(state['done'])}/{len(mine)}) in {time.process_time() - t0:.0f} s CPU",
                  flush=True)
    return path


def merge(scene_name, size, spp, seed, out, shards, partial=False):
    """Add up the shards' checkpoints into the reference file ``out``; return its noise.

    With ``partial``, the passes done so far are enough (each pass has its own seed, so
    any set of them is an unbiased sample); the file records the samples they hold."""
    from ..scenes import load_scene

    rgb, s1, s2, done = np.zeros((size * size, 3)), np.zeros(size * size), np.zeros(size * size), []
    for k in range(shards):
        with np.load(shard_path(out, k)) as f:
            rgb, s1, s2 = rgb + f["rgb"], s1 + f["s1"], s2 + f["s2"]
            done += list(f["done"])
    if not partial and sorted(done) != list(range(spp // PASS_SPP)):
        raise SystemExit(f"the shards hold {len(done)} of {spp // PASS_SPP} passes; run the missing shards first")
    n = len(done) * PASS_SPP
    noise = block_noise(s1, s2, n, size)
    image = (rgb / n).reshape(size, size, 3).astype(np.float32)
    np.savez_compressed(out, image=image, block_noise=noise.astype(np.float32),
                        light=light_mask(load_scene(scene_name), size), spp=n, seed=seed)
    return noise


def _block_sums(x, block=BLOCK):
    g = x.shape[0] // block
    return x.reshape(g, block, g, block).sum(axis=(1, 3))


def agreement(mean_a, var_a, mean_b, var_b, keep=None):
    """How far two independent estimates of the same blocks are apart, in their noise.

    Parameters
    ----------
    mean_a, var_a, mean_b, var_b : ndarray of shape (G, G)
        Each block's mean and the variance of that mean, for either render.
    keep : ndarray of shape (G, G) bool, optional
        The blocks to compare (default: all with some variance).

    Returns
    -------
    dict
        ``z`` (the kept blocks' ``(a - b) / sqrt(var_a + var_b)``), ``chi2`` (their sum of
        squares) and ``dof`` (how many), ``p`` (the chance of a larger ``chi2`` if both are
        unbiased), and the mean relative difference of ``a`` against ``b``.
    """
    from scipy import stats

    var = var_a + var_b
    keep = (var > 0) if keep is None else keep & (var > 0)
    z = (mean_a - mean_b)[keep] / np.sqrt(var[keep])
    chi2 = float(np.sum(z * z))
    return {"z": z, "chi2": chi2, "dof": int(z.size), "p": float(stats.chi2.sf(chi2, z.size)),
            "mean_difference": float(mean_a[keep].sum() / mean_b[keep].sum() - 1)}


def combine(ours, theirs, block=BLOCK):
    """One reference from two independent renders of the same image.

    Every ``block × block`` block is the renders' mean weighted by the inverse variance of
    their block means, ``(a / σ_a² + b / σ_b²) / (1 / σ_a² + 1 / σ_b²)``, which is unbiased
    when both are and has the variance ``1 / (1 / σ_a² + 1 / σ_b²)``, below either's; the
    weights are the blocks', not the pixels' (a pixel's variance from a few chunks is too
    noisy a weight), so the pixels of a block keep their shape.

    Parameters
    ----------
    ours : dict
        ``image`` (S, S, 3) and ``block_noise`` (S/block, S/block), the relative standard
        error of each block's mean (RGB summed): :func:`merge`'s file.
    theirs : dict
        ``image`` (S, S, 3) and ``variance_sum`` (S, S), each pixel's variance of its mean
        radiance summed over RGB: ``photonlab.bench_mitsuba.make_reference``'s file.

    Returns
    -------
    image : ndarray of shape (S, S, 3) float32
    block_noise : ndarray of shape (S/block, S/block) float32
    blocks : dict
        ``mean_ours``, ``var_ours``, ``mean_theirs``, ``var_theirs``: either render's
        block means (RGB summed) and their variances, of shape (S/block, S/block).
    """
    a = np.asarray(ours["image"], dtype=np.float64)
    b = np.asarray(theirs["image"], dtype=np.float64)
    if a.shape != b.shape or a.ndim != 3 or a.shape[0] % block:
        raise ValueError(f"the two renders must be the same (S, S, 3) size, a multiple of {block}: "
                         f"got {a.shape} and {b.shape}")
    n = block * block
    mean_a, mean_b = _block_sums(a.sum(axis=-1), block) / n, _block_sums(b.sum(axis=-1), block) / n
    var_a = (np.asarray(ours["block_noise"], dtype=np.float64) * mean_a) ** 2
    var_b = _block_sums(np.asarray(theirs["variance_sum"], dtype=np.float64), block) / n ** 2
    total = var_a + var_b
    # A block with no variance in either (black pixels) takes both halves alike.
    w_a = np.where(total > 0, var_b / np.where(total > 0, total, 1.0), 0.5)
    w = np.kron(w_a, np.ones((block, block)))[..., None]
    image = w * a + (1.0 - w) * b
    var = np.where(total > 0, var_a * var_b / np.where(total > 0, total, 1.0), 0.0)
    mean = w_a * mean_a + (1.0 - w_a) * mean_b
    noise = np.sqrt(var) / np.maximum(mean, 1e-300)
    return (image.astype(np.float32), noise.astype(np.float32),
            {"mean_ours": mean_a, "var_ours": var_a, "mean_theirs": mean_b, "var_theirs": var_b})


def write_combined(ours_file, theirs_file, out):
    """:func:`combine` two reference files into ``out`` (written atomically); return
    :func:`agreement` over the blocks that do not see the light."""
    from ..io import atomic_write

    with np.load(ours_file) as f:
        ours = {k: f[k] for k in f.files}
    with np.load(theirs_file) as f:
        theirs = {k: f[k] for k in f.files}
    if "variance_sum" not in theirs:
        raise SystemExit(f"{theirs_file} has no per-pixel variance of the RGB sum ('variance_sum'): "
                         "make it again with python -m photonlab.bench_mitsuba reference")
    image, noise, blocks = combine(ours, theirs)
    sees = ours["light"].reshape(noise.shape[0], BLOCK, noise.shape[1], BLOCK).any(axis=(1, 3))
    agree = agreement(blocks["mean_ours"], blocks["var_ours"], blocks["mean_theirs"], blocks["var_theirs"], ~sees)
    with atomic_write(out) as tmp:
        with open(tmp, "wb") as fh:
            np.savez_compressed(fh, image=image, block_noise=noise, light=ours["light"], spp=ours["spp"],
                                seed=ours["seed"], mitsuba_spp=int(theirs["spp"]),
                                **{k: v.astype(np.float32) for k, v in blocks.items()})
    return agree


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scene", default="cornell")
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--spp", type=int, default=4096)
    p.add_argument("--seed", type=int, default=2025)
    p.add_argument("--out", required=True, metavar="FILE.npz")
    p.add_argument("--shards", type=int, default=1)
    p.add_argument("--shard", type=int, default=None, help="trace only this shard (default: all, then merge)")
    p.add_argument("--merge", action="store_true", help="only merge the shards' checkpoints")
    p.add_argument("--partial", action="store_true", help="merge the passes done so far")
    p.add_argument("--combine", nargs=2, metavar=("OURS.npz", "MITSUBA.npz"),
                   help="only combine two finished references (ours and Mitsuba's) into --out")
    args = p.parse_args(argv)
    if args.combine:
        agree = write_combined(*args.combine, args.out)
        with np.load(args.out) as f:
            noise, spp, mts = f["block_noise"], int(f["spp"]), int(f["mitsuba_spp"])
        z = agree["z"]
        print(f"{args.out}: {spp} photonlab + {mts} Mitsuba paths per pixel; 8 × 8 block noise: median "
              f"{np.median(noise):.3%}, worst {noise.max():.3%}")
        print(f"the two renders, block by block (the light's blocks left out): chi² {agree['chi2']:.0f} over "
              f"{agree['dof']} blocks (p = {agree['p']:.3f}), largest |z| {np.abs(z).max():.2f}, "
              f"mean difference {agree['mean_difference']:+.3%}")
        return 0
    if args.spp % PASS_SPP or args.size % BLOCK:
        p.error(f"--spp must be a multiple of {PASS_SPP} and --size of {BLOCK}")
    if not args.merge:
        for k in ([args.shard] if args.shard is not None else range(args.shards)):
            run_shard(args.scene, args.size, args.spp, args.seed, args.out, k, args.shards)
        if args.shard is not None:
            return 0
    noise = merge(args.scene, args.size, args.spp, args.seed, args.out, args.shards, args.partial)
    with np.load(args.out) as f:
        spp = int(f["spp"])
    print(f"{args.out}: {spp} spp; 8 × 8 block noise (relative standard error): median {np.median(noise):.3%}, "
          f"99th percentile {np.percentile(noise, 99):.3%}, worst {noise.max():.3%}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
