"""Mitsuba 3, the comparator of issue 15's goal 5: a scene as a Mitsuba scene, its scalar path
tracer run for a given wall time, and an image's error against the committed reference.

Mitsuba is optional (``pip install "photonlab[bench]"``) and only this module imports it,
inside its functions; :func:`mitsuba_or_none` says whether it is there.

The export is exact for what the Box holds: each object's triangles become one Mitsuba mesh
(the same vertices, the same split of every quad into two triangles), spheres stay analytic
spheres, a diffuse material is Mitsuba's ``diffuse`` wrapped in ``twosided`` (photonlab's
walls reflect on both sides), a mirror is a ``conductor`` of material ``none`` (reflectance
one) scaled by its specular albedo, glass a smooth ``dielectric`` of the same index in air,
and a square light an ``area`` emitter of the same radiance on the light's own quad, which
also reflects with its material. The camera is the same pinhole (field of view, square
pixels, a box pixel filter). Radiance is in the scene's units on both sides; lengths do not
enter it. Anything else (glossy lobes, mixed materials, other lights) is refused by name.

Run as a module it makes the reference image (``python -m photonlab.bench_mitsuba reference``),
renders for a time (``render``), or checks the export against photonlab's own path tracer
(``check``); see ``benchmarks/reference/README.md``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

#: Mitsuba's CPU variant without vectorisation: "Mitsuba 3's scalar path tracer".
VARIANT = "scalar_rgb"

#: The converged Box at 256 x 256 (``benchmarks/reference/README.md`` says how it was made).
REFERENCE = Path(__file__).resolve().parent.parent / "benchmarks" / "reference" / "box_mitsuba_256.npz"

MISSING = 'Mitsuba 3 is not installed: pip install "photonlab[bench]" (or pip install "mitsuba>=3.5,<4")'


def mitsuba_or_none(variant=VARIANT):
    """The ``mitsuba`` module with ``variant`` set, or None where Mitsuba is not installed."""
    try:
        import mitsuba as mi
    except ImportError:
        return None
    mi.set_variant(variant)
    return mi


def _mitsuba(variant=VARIANT):
    mi = mitsuba_or_none(variant)
    if mi is None:
        from .errors import OptionError

        raise OptionError(MISSING)
    return mi


def _rgb(value):
    return {"type": "rgb", "value": [float(v) for v in value]}


def _bsdf(materials, m):
    """Mitsuba's BSDF for photonlab material ``m``: diffuse, perfect mirror or smooth glass."""
    name, a_d, a_s, ior = materials.names[m], materials.diffuse[m], materials.specular[m], materials.ior[m]
    if ior > 0:
        return {"type": "dielectric", "int_ior": float(ior), "ext_ior": 1.0}
    if a_s.max() > 0 and a_d.max() == 0 and np.isinf(materials.exponent[m]):
        return {"type": "conductor", "material": "none", "specular_reflectance": _rgb(a_s)}
    if a_s.max() == 0:
        return {"type": "twosided", "bsdf": {"type": "diffuse", "reflectance": _rgb(a_d)}}
    raise ValueError(f"material {name!r} ({materials.kind[m]}) has no exact Mitsuba counterpart here; "
                     "only diffuse, perfect mirrors and smooth glass are exported")


def _mesh(mi, name, triangles, bsdf, emitter=None):
    """One Mitsuba mesh of ``triangles`` (T, 3, 3), its vertices unshared, as photonlab's."""
    props = mi.Properties()
    props["bsdf"] = mi.load_dict(bsdf)
    if emitter is not None:
        props["emitter"] = mi.load_dict(emitter)
    vertices = np.asarray(triangles, dtype=np.float64).reshape(-1, 3)
    mesh = mi.Mesh(name, len(vertices), len(triangles), props=props)
    params = mi.traverse(mesh)
    params["vertex_positions"] = vertices.astype(np.float32).ravel()
    params["faces"] = np.arange(len(vertices), dtype=np.uint32)
    params.update()
    return mesh


def _sensor(mi, camera, width, height, spp):
    """The pinhole camera: photonlab keeps square pixels by fitting the film's wider side."""
    half_w = np.tan(np.radians(camera.fov_x_deg) / 2)
    half_h = np.tan(np.radians(camera.fov_y_deg) / 2)
    axis, fov = ("x", camera.fov_x_deg) if width / height > half_w / half_h else ("y", camera.fov_y_deg)
    position = np.asarray(camera.position, dtype=float)
    return {"type": "perspective", "fov": float(fov), "fov_axis": axis,
            "to_world": mi.ScalarTransform4f().look_at(origin=position.tolist(),
                                                       target=(position + camera.direction).tolist(),
                                                       up=np.asarray(camera.up, float).tolist()),
            "film": {"type": "hdrfilm", "width": int(width), "height": int(height), "rfilter": {"type": "box"},
                     "pixel_format": "rgb", "component_format": "float32"},
            "sampler": {"type": "independent", "sample_count": int(spp)}}


def mitsuba_scene(scene, width, height, spp=1, mi=None):
    """The scene as a Mitsuba scene dict, ready for ``mi.load_dict``.

    Parameters
    ----------
    scene : Scene or str
    width, height, spp : int
    mi : module, optional
        ``mitsuba`` with a variant set (:data:`VARIANT` by default).

    Returns
    -------
    dict
    """
    from .scenes import SquareLight, load_scene

    mi = mi or _mitsuba()
    scene = load_scene(scene)
    mats = scene.materials
    out = {"type": "scene", "integrator": {"type": "path", "max_depth": -1},
           "sensor": _sensor(mi, scene.camera, width, height, spp)}
    lights = list(scene.lights)
    for light in lights:
        if not isinstance(light, SquareLight):
            raise ValueError(f"light {light.name!r} ({type(light).__name__}) is not exported; only square lights are")
    for o, name in enumerate(scene.objects):
        for m in np.unique(scene.triangle_material[scene.triangle_object == o]):
            tri = scene.triangles[(scene.triangle_object == o) & (scene.triangle_material == m)]
            # A square light's quad is an object of its own: its front emits.
            light = next((li for li in lights if li.material is not None and li.triangles.shape == tri.shape
                          and np.allclose(li.triangles, tri)), None)
            emitter = {"type": "area", "radiance": _rgb(light.radiance)} if light is not None else None
            out[f"{name}_{m}"] = _mesh(mi, name, tri, _bsdf(mats, m), emitter)
    for light in lights:
        if light.material is None:
            # A light that is no surface: its quad emits and reflects nothing.
            q = light.vertices
            out[f"light_{light.name}"] = _mesh(mi, light.name, [[q[0], q[1], q[2]], [q[0], q[2], q[3]]],
                                               {"type": "diffuse", "reflectance": _rgb((0, 0, 0))},
                                               {"type": "area", "radiance": _rgb(light.radiance)})
    for c, r, m, o in zip(scene.sphere_center, scene.sphere_radius, scene.sphere_material, scene.sphere_object):
        out[f"{scene.objects[o]}"] = {"type": "sphere", "center": [float(x) for x in c], "radius": float(r),
                                      "bsdf": _bsdf(mats, m)}
    return out


def render_mitsuba(scene, width, height, spp, seed=0, mi=None):
    """Mitsuba's path tracer: the image (H, W, 3) float32 of ``spp`` samples per pixel."""
    mi = mi or _mitsuba()
    loaded = mi.load_dict(mitsuba_scene(scene, width, height, spp, mi))
    return np.array(mi.render(loaded, spp=int(spp), seed=int(seed)), dtype=np.float32)


def render_mitsuba_for(scene, width, height, deadline, seed=0, mi=None):
    """Mitsuba's path tracer in passes of one sample per pixel until the wall-clock time
    ``deadline`` (``time.time()`` seconds) would be passed; at least one pass.

    Returns
    -------
    image : ndarray of shape (H, W, 3) float32
        The mean of the passes.
    spp : int
        Passes made, each one sample per pixel.
    """
    mi = mi or _mitsuba()
    loaded = mi.load_dict(mitsuba_scene(scene, width, height, 1, mi))
    total, spp, last = np.zeros((height, width, 3)), 0, 0.0
    while spp == 0 or time.time() + last < deadline:
        t0 = time.time()
        total += np.array(mi.render(loaded, spp=1, seed=int(seed) * 1_000_003 + spp))
        spp += 1
        last = time.time() - t0
    return (total / spp).astype(np.float32), spp


def load_reference(path=REFERENCE):
    """The reference: ``image`` and ``variance`` (its per-pixel variance of the mean), both
    (H, W, 3) float32, and what made it (``spp``, ``variant``, ``mitsuba``, ``note``)."""
    from .files import read_npz

    data = read_npz(path, {"image": 3, "variance": 3, "spp": 0}, what="the Mitsuba reference image",
                    optional=("variant", "mitsuba", "note"))
    return {k: (v if v.ndim else v.item()) for k, v in data.items()}


def relative_rmse(image, reference, variance=None):
    """Root-mean-square error over every pixel and channel, over the reference's mean.

    ``E[(x − r)²] = E[(x − μ)²] + Var(r)`` for a reference ``r`` of mean μ independent of
    ``x``: with the reference's ``variance`` (of its mean, per pixel) its own noise is taken
    out, so a finite reference does not flatter the noisier image.

    Parameters
    ----------
    image, reference : ndarray of shape (H, W, 3)
    variance : ndarray of shape (H, W, 3), optional

    Returns
    -------
    float
    """
    image, reference = np.asarray(image, float), np.asarray(reference, float)
    if image.shape != reference.shape:
        raise ValueError(f"image of shape {image.shape} against a reference of shape {reference.shape}; "
                         "render at the reference's size")
    mse = np.mean((image - reference) ** 2)
    if variance is not None:
        mse = max(mse - float(np.mean(variance)), 0.0)
    return float(np.sqrt(mse) / np.mean(reference))


def make_reference(out, size=256, spp=2048, chunks=32, workdir=None, seed=2025, progress=True, scene="box"):
    """A converged image of ``scene`` (the Box) by Mitsuba's path tracer: ``chunks`` independent renders
    of ``spp / chunks`` samples per pixel, kept in ``workdir`` as they finish (a stopped run
    goes on where it stopped), then their mean and the variance of that mean per pixel."""
    import json
    import platform
    import sys

    mi = _mitsuba()
    workdir = Path(workdir or Path(out).with_suffix(".chunks"))
    workdir.mkdir(parents=True, exist_ok=True)
    per = spp // chunks
    seconds = 0.0
    for i in range(chunks):
        part = workdir / f"chunk{i:03d}.npy"
        if part.exists():
            continue
        t0 = time.time()
        # Written whole or not at all: a run stopped mid-save must not leave a short chunk.
        tmp = part.with_name(part.stem + ".partial.npy")
        np.save(tmp, render_mitsuba(scene, size, size, per, seed + i, mi))
        tmp.replace(part)
        seconds += time.time() - t0
        if progress:
            print(f"chunk {i + 1}/{chunks}: {per} spp in {time.time() - t0:.1f} s", file=sys.stderr, flush=True)
    parts = np.stack([np.load(workdir / f"chunk{i:03d}.npy") for i in range(chunks)]).astype(np.float64)
    note = {"scene": scene, "size": size, "spp": per * chunks, "chunks": chunks, "seed": seed, "variant": VARIANT,
            "mitsuba": mi.__version__, "integrator": "path, max_depth -1 (Russian roulette from depth 5)",
            "seconds_this_run": round(seconds, 1), "python": platform.python_version(),
            "date": time.strftime("%Y-%m-%d")}
    np.savez_compressed(out, image=parts.mean(axis=0).astype(np.float32),
                        variance=(parts.var(axis=0, ddof=1) / chunks).astype(np.float32),
                        # The RGB sum's own variance: the channels of one path are correlated,
                        # so the channels' variances do not add up to it.
                        variance_sum=(parts.sum(axis=-1).var(axis=0, ddof=1) / chunks).astype(np.float32),
                        spp=per * chunks, variant=VARIANT, mitsuba=mi.__version__, note=json.dumps(note))
    return note


def check_against_path_tracer(size=32, mitsuba_spp=4096, path_spp=1024, block=8, seed=1, progress=True, save=None):
    """The export checked against photonlab's path tracer: two independent renders each, at
    ``size`` x ``size``; the image's mean and each ``block`` x ``block`` block's mean compared
    in units of their standard error.

    Pixels are independent, so a block mean's variance is the sum of its pixels' variances
    over the block's pixel count squared; each pixel's variance of the mean of two renders is
    estimated by ``((a − b) / 2)²``, which summed over a block has many degrees of freedom.

    Returns
    -------
    dict
        ``mean_mitsuba``, ``mean_path``, ``se`` (3,) each; ``z_image`` (3,); ``z_blocks``
        (blocks, 3); the spp and seconds of each side.
    """
    import sys

    from .render.renderer import render, settings_for

    mi = _mitsuba()

    def note(text):
        if progress:
            print(text, file=sys.stderr, flush=True)

    runs = {"mitsuba": [], "path": []}
    seconds = {"mitsuba": 0.0, "path": 0.0}
    for k in range(2):
        note(f"Mitsuba, {size}x{size}, {mitsuba_spp} spp, run {k + 1} of 2")
        t0 = time.perf_counter()
        runs["mitsuba"].append(render_mitsuba("box", size, size, mitsuba_spp, seed + k, mi).astype(float))
        seconds["mitsuba"] += time.perf_counter() - t0
        note(f"photonlab --method path, {size}x{size}, {path_spp} spp, run {k + 1} of 2")
        t0 = time.perf_counter()
        r = render("box", settings_for(method="path", width=size, height=size, spp=path_spp, seed=seed + k))
        runs["path"].append(np.asarray(r.image, float))
        seconds["path"] += time.perf_counter() - t0
    if save:
        np.savez_compressed(save, mitsuba=np.stack(runs["mitsuba"]), path=np.stack(runs["path"]))
    return compare_renders(runs["mitsuba"], runs["path"], block) | {
        "size": size, "spp": {"mitsuba": 2 * mitsuba_spp, "path": 2 * path_spp}, "seconds": seconds}


def compare_renders(first, second, block=8):
    """Two renderers' images compared, each given as two independent renders (H, W, 3): the
    image means and the ``block`` x ``block`` block means, in units of their standard error
    (see :func:`check_against_path_tracer`)."""
    h, w = first[0].shape[:2]
    nh, nw = h // block, w // block

    def blocks(x):
        return x[: nh * block, : nw * block].reshape(nh, block, nw, block, 3).sum(axis=(1, 3)).reshape(-1, 3)

    def mean_and_var(pair):
        a, b = (np.asarray(x, float) for x in pair)
        return (a + b) / 2, ((a - b) / 2) ** 2

    m_1, v_1 = mean_and_var(first)
    m_2, v_2 = mean_and_var(second)
    diff, var = m_1 - m_2, v_1 + v_2
    n_px, n_block = h * w, block * block
    return {"block": block, "mean_mitsuba": m_1.mean(axis=(0, 1)), "mean_path": m_2.mean(axis=(0, 1)),
            "se": np.sqrt(var.sum(axis=(0, 1))) / n_px,
            "z_image": diff.sum(axis=(0, 1)) / np.sqrt(var.sum(axis=(0, 1))),
            "z_blocks": (blocks(diff) / n_block) / np.maximum(np.sqrt(blocks(var)) / n_block, 1e-300)}


def main(argv=None):
    import argparse
    import json
    import sys

    parser = argparse.ArgumentParser(prog="python -m photonlab.bench_mitsuba", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="what", required=True)
    p = sub.add_parser("reference", help="make the converged reference image (long)")
    p.add_argument("--out", default=str(REFERENCE))
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--spp", type=int, default=2048)
    p.add_argument("--chunks", type=int, default=32)
    p.add_argument("--scene", default="box")
    p.add_argument("--seed", type=int, default=2025)
    p.add_argument("--workdir", help="where the chunks are kept (default: OUT with .chunks)")
    p = sub.add_parser("render", help="render the Box for a wall time, whole process (the bench runs this)")
    p.add_argument("--size", type=int, default=256)
    p.add_argument("--deadline", type=float, required=True, help="time.time() at which to stop")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, metavar="IMG.npy")
    p = sub.add_parser("check", help="the export against photonlab's path tracer at low resolution")
    p.add_argument("--size", type=int, default=32)
    p.add_argument("--mitsuba-spp", type=int, default=4096)
    p.add_argument("--path-spp", type=int, default=1024)
    p.add_argument("--save", metavar="RUNS.npz", help="keep the four renders")
    args = parser.parse_args(argv)
    if args.what == "reference":
        print(json.dumps(make_reference(args.out, args.size, args.spp, args.chunks, args.workdir, args.seed,
                                        scene=args.scene)))
    elif args.what == "render":
        image, spp = render_mitsuba_for("box", args.size, args.size, args.deadline, args.seed)
        np.save(args.out, image)
        print(json.dumps({"spp": spp}))
    else:
        r = check_against_path_tracer(args.size, args.mitsuba_spp, args.path_spp, save=args.save)
        zb = np.abs(r["z_blocks"])
        print(f"Box {r['size']}x{r['size']}: Mitsuba {r['spp']['mitsuba']} spp ({r['seconds']['mitsuba']:.0f} s), "
              f"photonlab --method path {r['spp']['path']} spp ({r['seconds']['path']:.0f} s)")
        for c, ch in enumerate("RGB"):
            print(f"  {ch}: image mean Mitsuba {r['mean_mitsuba'][c]:.5f}, photonlab path {r['mean_path'][c]:.5f}, "
                  f"difference {r['mean_mitsuba'][c] - r['mean_path'][c]:+.5f} = {r['z_image'][c]:+.2f} sigma")
        print(f"  {len(zb)} blocks of {r['block']}x{r['block']} px x 3 channels: max |z| {zb.max():.2f}, "
              f"|z| > 3 in {(zb > 3).sum()} of {zb.size} (about {zb.size * 0.0027:.1f} expected by chance)")
        worst = np.unravel_index(np.argmax(zb), zb.shape)
        n = r["size"] // r["block"]
        print(f"  largest |z|: block row {worst[0] // n}, column {worst[0] % n}, channel {'RGB'[worst[1]]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
