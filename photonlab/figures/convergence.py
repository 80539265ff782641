"""Error against time on the Box: path tracing falls as 1/√t, progressive photon mapping
keeps falling with its passes, and photon mapping's time is its final gathering whatever
its photon count (appendix slide "Progressive photon mapping", lesson 11).

Every point is a real run of the renderer: photon mapping (the four terms) with ever more
photons, path tracing with ever more samples, and one progressive run whose image is taken
after 1, 2, 4, ... passes. The error is measured against a path-traced reference of another
seed, on the luminance averaged over blocks of pixels (the noise of one pixel would hide
the bias that the blocks show).
"""

from __future__ import annotations

import numpy as np

from .common import new_figure, save_figure, timer
from ..stages.color import LUMINANCE

#: Per quality: image side, reference spp, path-tracing spp, photon-mapping global photons,
#: progressive passes (and photons per pass, eye samples per pixel), block side.
RUNS = {
    "draft": dict(size=8, ref_spp=16, path_spp=(2, 4), photons=(2000,), passes=2,
                  per_pass=1000, sppm_spp=1, block=4),
    "final": dict(size=64, ref_spp=4096, path_spp=(16, 64, 256, 1024), photons=(25_000, 50_000, 100_000, 200_000,
                                                                                  400_000),
                  passes=256, per_pass=100_000, sppm_spp=16, block=8),
}



def block_error(image, reference, block):
    """Mean relative error of the luminance over blocks of ``block`` × ``block`` pixels.

    Parameters
    ----------
    image, reference : ndarray of shape (H, W, 3)
    block : int
        Divides H and W.

    Returns
    -------
    float
    """
    return float(np.mean(np.abs(block_luminance(image, block) / np.maximum(block_luminance(reference, block), 1e-12)
                                - 1)))


def block_luminance(image, block):
    """The luminance of ``image (H, W, 3)`` averaged over blocks: shape (H / block, W / block)."""
    h, w = np.shape(image)[:2]
    return (np.asarray(image, float) @ LUMINANCE).reshape(h // block, block, w // block, block).mean(axis=(1, 3))


def convergence_runs(quality="final", workers=None):
    """The runs of the figure: ``{method: [(seconds, error), ...]}``.

    Every run is one process's work on one core (``workers=1`` inside it); the runs
    themselves are shared among ``workers`` forked processes (one per core by default),
    the longest first, so that two cores finish them in about half the time without
    changing any run's own time.
    """
    from ..forked import default_workers
    from ..render.parallel import map_forked

    run = RUNS[quality]
    jobs = ([("reference", run["ref_spp"]), ("progressive photon mapping", run["passes"])]
            + [("path tracing", spp) for spp in run["path_spp"][::-1]]
            + [("photon mapping", photons) for photons in run["photons"][::-1]])
    done = dict(zip(jobs, map_forked(lambda job: _convergence_job(quality, *job), jobs,
                                     default_workers() if workers is None else workers)))
    ref = done[("reference", run["ref_spp"])]
    curves = {"path tracing": [], "photon mapping": [], "progressive photon mapping": []}
    for (method, _), result in sorted(done.items(), key=lambda item: item[0][1]):
        if method == "progressive photon mapping":
            curves[method] = [(sec, block_error(img, ref, run["block"])) for _, (img, sec) in sorted(result.items())]
        elif method != "reference":
            seconds, image = result
            curves[method].append((seconds, block_error(image, ref, run["block"])))
    return curves


def _convergence_job(quality, method, amount):
    """One run of the figure on one core: the reference image, a path-tracing or a
    photon-mapping ``(seconds, image)``, or the progressive run's ``{passes: (image,
    seconds)}`` after 1, 2, 4, ... passes."""
    from ..geometry import scene_geometry
    from ..pipeline import Pipeline
    from ..render.integrators.base import Task
    from ..render.integrators.sppm import ProgressivePhotonMapping
    from ..render.renderer import render, settings_for
    from ..scenes import load_scene

    run = RUNS[quality]
    n = run["size"]
    scene = load_scene("box")
    scene_geometry(scene)
    common = dict(width=n, height=n, workers=1)
    if method == "reference":
        return render(scene, method="path", spp=amount, seed=1, **common).image
    if method == "path tracing":
        r = render(scene, method="path", spp=amount, **common)
        return r.timings["total"], r.image
    if method == "photon mapping":
        r = render(scene, settings_for("default", method="photon", n_global=amount, n_caustic=amount // 2, **common))
        return r.timings["total"], r.image
    s = settings_for("default", method="sppm", spp=run["sppm_spp"], iterations=amount,
                     photons_per_iteration=run["per_pass"], **common).validated()
    at = tuple(2**i for i in range(int(np.log2(amount)) + 1))
    _, images = ProgressivePhotonMapping(scene, s, Pipeline()).passes(Task(0, n, np.random.SeedSequence(0)), at)
    return images


def make_progressive_convergence(out_path, quality="final"):
    """Error against time on the Box for photon mapping, progressive photon mapping and path tracing.

    Returns
    -------
    dict
        ``photons`` (the largest photon-mapping run's and the progressive run's), ``seconds``.
    """
    with timer() as t:
        curves = convergence_runs(quality)
        run = RUNS[quality]
        fig = new_figure(9.5, 5.2)
        ax = fig.add_subplot()
        styles = {"path tracing": "o-", "photon mapping": "s-", "progressive photon mapping": "^-"}
        for name, points in curves.items():
            sec, err = np.array(points).T
            ax.loglog(sec, 100 * err, styles[name], label=name, ms=7, lw=2)
        from matplotlib.ticker import FuncFormatter

        # Plain numbers on the log axes (0.6, 2, 10), not powers of ten.
        plain = FuncFormatter(lambda v, _: f"{v:g}")
        some = FuncFormatter(lambda v, _: f"{v:g}" if f"{v:g}"[0] in "236" else "")
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_formatter(plain)
            axis.set_minor_formatter(some)
        ax.tick_params(labelsize=15, which="both")
        ax.set_xlabel("seconds", fontsize=16)
        ax.set_ylabel(f"mean error over {run['block']}×{run['block']} blocks (%)", fontsize=16)
        ax.set_title(f"the Box at {run['size']}², against path tracing at {run['ref_spp']} spp", fontsize=17)
        ax.legend(fontsize=15)
        ax.grid(True, which="both", lw=0.3)
        save_figure(fig, out_path, quality, floor=16)
    return {"photons": {"global": run["photons"][-1], "progressive": run["passes"] * run["per_pass"]},
            "seconds": t["seconds"]}


def progressive_table(reference, passes=256, per_pass=100_000, spp=16, size=64, seed=0):
    """The error of one progressive run on the Box after 1, 2, 4, ... passes (the table of
    lessons/11_progressive/README.md).

    Parameters
    ----------
    reference : ndarray of shape (size, size, 3)
        A path-traced image of the Box (``photonlab render box --method path --hdr REF.npy``).

    Returns
    -------
    list of (int, float, float, float, float)
        Passes, seconds, error of the mean luminance, mean and worst error over 8 × 8 blocks.
    """
    from ..geometry import scene_geometry
    from ..pipeline import Pipeline
    from ..render.integrators.base import Task
    from ..render.integrators.sppm import ProgressivePhotonMapping
    from ..render.renderer import settings_for
    from ..scenes import load_scene

    scene = load_scene("box")
    scene_geometry(scene)
    s = settings_for("default", width=size, height=size, spp=spp, method="sppm", iterations=passes,
                     photons_per_iteration=per_pass, workers=1).validated()
    at = tuple(2**i for i in range(int(np.log2(passes)) + 1))
    _, images = ProgressivePhotonMapping(scene, s, Pipeline()).passes(Task(0, size, np.random.SeedSequence(seed)), at)
    ref = np.asarray(reference, float)
    rows = []
    for k, (img, sec) in sorted(images.items()):
        rel = np.abs(block_luminance(img, 8) / block_luminance(ref, 8) - 1)
        rows.append((k, sec, float((img @ LUMINANCE).mean() / (ref @ LUMINANCE).mean() - 1), float(rel.mean()),
                     float(rel.max())))
    return rows


if __name__ == "__main__":
    # python -m photonlab.figures.convergence draft|final [OUT.png]
    # python -m photonlab.figures.convergence table REF.npy [PASSES]
    import sys

    q = sys.argv[1] if len(sys.argv) > 1 else "final"
    if q == "table":
        for k, sec, mean, blocks, worst in progressive_table(np.load(sys.argv[2]), *map(int, sys.argv[3:4])):
            print(f"K = {k:4d}  {sec:7.1f} s  mean {100 * mean:+.2f} %  blocks {100 * blocks:.2f} %  worst {100 * worst:.2f} %")
    else:
        print(make_progressive_convergence(sys.argv[2] if len(sys.argv) > 2 else f"progressive_convergence_{q}.png", q))
