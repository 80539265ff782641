"""The photon tracing pass in seeded chunks, for many processes or a Dask cluster.

Each map is filled by ``chunks`` independent chunks: chunk ``c`` has its own stream (a
child of the seed's ``SeedSequence``) and fills its share ``n_c`` of the map exactly as
:func:`photonlab.tracer.trace_photons` fills a whole one, stopping at the photon that
filled its share and counting the ``N_c`` photons it emitted to get there. The chunks'
photons are then one map of ``N = Σ N_c`` emitted photons: a photon of chunk ``c`` carried
``Φ / N_c`` times its path's factors, and the estimator wants ``Φ / N``, so its power is
scaled by ``N_c / N`` (the slide's ``Φ / N_emitted``, for the total count).

The number of chunks is fixed (``DEFAULT_CHUNKS``, or the caller's), never taken from the
number of workers, and the chunks are merged in their own order: the same seed gives the
same maps, bit for bit, in one process or on any cluster. They are not the maps of
``trace_photons`` with that seed (other streams, the same distribution).
"""

from __future__ import annotations

import warnings

import numpy as np

from .tracer import PhotonMaps, StoredPhotons, _fill_map, checked_request

#: A chunk's first batch emits this fraction of the photons it stores. Each of the Box's
#: global photons is stored 1.67 times on average: a first batch of the chunk's own count
#: stored 40 % more than the chunk keeps, which is traced and cut. A quarter learns the rate
#: first; the batches after it are sized by it (``tracer._fill_map``).
PILOT_FRACTION = 0.25

#: Chunks per map: enough to keep a few dozen workers busy, few enough that a chunk's
#: overhead (a task, its scene on the worker) stays small next to its photons.
DEFAULT_CHUNKS = 16


def chunk_targets(target, chunks):
    """The photons each chunk stores: ``target`` split into ``chunks`` near-equal shares.

    Returns
    -------
    list of int
        ``chunks`` numbers (fewer when ``target < chunks``) summing to ``target``.
    """
    chunks = max(1, min(chunks, target))
    return [target // chunks + (c < target % chunks) for c in range(chunks)] if target else []


def trace_chunk(scene_and_pipeline, job):
    """Fill one chunk of one map; the task a worker runs.

    Parameters
    ----------
    scene_and_pipeline : (Scene, Pipeline, int)
        The scene, the stages and ``max_bounces``: the same for every chunk, sent once per worker.
    job : (str, int, numpy.random.SeedSequence)
        ``"global"`` or ``"caustic"``, the photons to store, the chunk's stream.

    Returns
    -------
    (str, StoredPhotons, int, int, list of str)
        The map's name, its photons (power for the chunk's own emitted count), bounces,
        rays, and the warnings raised.
    """
    scene, pipeline, max_bounces = scene_and_pipeline
    kind, target, seed = job
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        stored, bounces, rays, _ = _fill_map(scene, pipeline, target, np.random.default_rng(seed),
                                             kind == "caustic", max_bounces, False, 0,
                                             first_batch=max(PILOT_FRACTION * target, 250))
    return kind, stored, bounces, rays, [str(w.message) for w in caught]


def merge_chunks(parts):
    """One map from its chunks' photons, power rescaled to the total emitted count.

    Parameters
    ----------
    parts : list of StoredPhotons
        In chunk order; each one's power is for its own ``emitted``.

    Returns
    -------
    StoredPhotons
    """
    parts = [p for p in parts if p.emitted]
    n_emitted = sum(p.emitted for p in parts)
    if not parts or not any(len(p) for p in parts):
        return StoredPhotons.empty()
    # Φ / N_c per photon of chunk c becomes Φ / N for the N photons emitted by all chunks.
    power = np.concatenate([p.power * (p.emitted / n_emitted) for p in parts])
    cat = {k: np.concatenate([getattr(p, k) for p in parts]) for k in ("position", "direction", "normal", "bounces",
                                                                      "surface")}
    return StoredPhotons(cat["position"], cat["direction"], power, n_emitted, cat["normal"], cat["bounces"],
                         cat["surface"])


def chunk_jobs(scene, n_global, n_caustic, seed, chunks=DEFAULT_CHUNKS):
    """The chunks' jobs ``(map, photons, SeedSequence)``, global map first.

    The two maps draw from independent children of the seed, as in ``trace_photons``, and
    each map's chunks from independent children of its own.
    """
    root = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    seq_global, seq_caustic = root.spawn(2)
    jobs = []
    for kind, target, seq in (("global", n_global, seq_global), ("caustic", n_caustic, seq_caustic)):
        if kind == "caustic" and not len(scene.specular_bounding_spheres[1]):
            continue
        targets = chunk_targets(target, chunks)
        jobs += [(kind, t, s) for t, s in zip(targets, seq.spawn(len(targets)))]
    return jobs


def trace_photons_chunked(scene, n_global, n_caustic=0, *, seed=0, pipeline=None, max_bounces=1000,
                          chunks=DEFAULT_CHUNKS, scheduler=None, progress=False):
    """Trace both photon maps in ``chunks`` seeded chunks each, here or on a Dask cluster.

    Parameters
    ----------
    scene : Scene or str
    n_global, n_caustic : int
        Photons each map holds (exactly, as with ``trace_photons``).
    seed : int or numpy.random.SeedSequence
    pipeline : Pipeline, optional
    max_bounces : int
    chunks : int
        Chunks per map; the maps depend on it (and on the seed), not on the workers.
    scheduler : str or distributed.Client, optional
        ``"local"``, a scheduler address or a Client (:func:`photonlab.cluster.connect`);
        None traces the chunks one after the other in this process.
    progress : bool
        A bar of chunks done.

    Returns
    -------
    PhotonMaps
    """
    from .geometry import scene_geometry
    from .pipeline import Pipeline

    scene, n_global, n_caustic = checked_request(scene, n_global, n_caustic)
    pipeline = pipeline or Pipeline()
    jobs = chunk_jobs(scene, n_global, n_caustic, seed, chunks)
    # Built here once, and sent with the scene: no worker builds the BVH again.
    scene_geometry(scene)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(jobs), unit="chunk", desc="photon chunks", leave=False)
    done = (lambda _: bar.update(1)) if bar else None
    shared = (scene, pipeline, max_bounces)
    from .cluster import run_all

    try:
        results = run_all(scheduler, trace_chunk, shared, jobs, done)
    finally:
        if bar:
            bar.close()
    for message in dict.fromkeys(m for r in results for m in r[4]):
        warnings.warn(f"{message} (in one chunk of {chunks})", RuntimeWarning, stacklevel=2)
    maps = {kind: merge_chunks([r[1] for r in results if r[0] == kind]) for kind in ("global", "caustic")}
    return PhotonMaps(maps["global"], maps["caustic"], scene.name, sum(r[2] for r in results), {},
                      sum(r[3] for r in results))
