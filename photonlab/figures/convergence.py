"""Error against time on the Box: photon mapping plateaus at its bias, progressive photon
mapping keeps falling, path tracing falls as 1/√t (appendix slide "Progressive photon
mapping", lesson 11).

Every point is a real run of the renderer: photon mapping (the four terms) with ever more
photons, path tracing with ever more samples, and one progressive run whose image is taken
after 1, 2, 4, ... passes. The error is measured against a path-traced reference of another
seed, on the luminance averaged over blocks of pixels (the noise of one pixel would hide
the bias that the blocks show).
"""

from __future__ import annotations

import numpy as np

from .common import new_figure, save_figure, timer

#: Per quality: image side, reference spp, path-tracing spp, photon-mapping global photons,
#: progressive passes (and photons per pass, eye samples per pixel), block side.
RUNS = {
    "draft": dict(size=8, ref_spp=16, path_spp=(2, 4), photons=(2000,), passes=2,
                  per_pass=1000, sppm_spp=1, block=4),
    "final": dict(size=64, ref_spp=4096, path_spp=(16, 64, 256, 1024), photons=(25_000, 50_000, 100_000, 200_000,
                                                                                  400_000),
                  passes=256, per_pass=100_000, sppm_spp=16, block=8),
}

LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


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
    from ..render.parallel import default_workers, map_forked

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
