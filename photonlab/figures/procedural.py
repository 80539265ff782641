"""Figures of the procedural scenes: the Fractal Box (and its photon-cost benchmark), the
Little Matterhorn and the Mies house at 3 pm and 6 pm.

The scenes are built by :mod:`photonlab.scenes.procedural` and loaded by name through
:func:`photonlab.scenes.load_scene`; the renders use the real renderer like
:mod:`.renders`.
"""

from __future__ import annotations

import numpy as np

from .common import COLORS, new_figure, preset, save_figure, timer
from .renders import _save_render, capped_exposure, render_scene, showcase, showcase_size
from ..stages.color import LUMINANCE

#: Width : height of the outdoor renders. The daylight scenes' cameras are square; a wide
#: frame crops sky and lawn (the renderer keeps square pixels by narrowing the vertical
#: field of view) and leaves the house or the mountain.
MIES_ASPECT = 16 / 9
MATTERHORN_ASPECT = 4 / 3
#: Width (px) of the final showcase renders: sharp when projected full-slide.
SHOWCASE_WIDTH = 1024


#: Draft builds of the big meshes: coarser, so the draft run stays within its minutes.
DRAFT_SCENE = {"fractal_box": {"resolution": 40}, "matterhorn": {"resolution": 120}}
#: Final builds that differ from the scenes' defaults. The fractal Box at 256 cells per wall
#: side (655 362 triangles) is a finer triangulation of the same surface as its default 128
#: (:func:`~photonlab.scenes.procedural.fractal.fbm_heightfield`): at 1024² each flat facet
#: of the 128 is a block of about five pixels and the walls looked pixelated; at 256 two.
FINAL_SCENE = {"fractal_box": {"resolution": 256}}


def _wide(quality, aspect, final_width):
    p = preset(quality)
    width = final_width if quality == "final" else p["size"]
    return width, int(round(width / aspect))


def _load(name, quality, **options):
    """Load a procedural scene; draft quality builds the big meshes coarser, final quality
    as :data:`FINAL_SCENE` says."""
    from ..scenes import load_scene

    builds = DRAFT_SCENE if quality == "draft" else FINAL_SCENE
    return load_scene(name, **{**builds.get(name, {}), **options})




def sunlit_exposure(day, albedo, level=0.92):
    """A camera exposure fixed by the daylight, not by the image: a diffuse surface of
    ``albedo`` facing the sun, lit by the sun and the whole sky, maps to ``level``.

    Like a photographer's "sunny 16" rule, it does not look at the picture, so two images
    exposed with the same value compare: a dimmer light makes a darker image.

    Parameters
    ----------
    day : photonlab.scenes.procedural.solar.Daylight
    albedo : float
        Reflectance of the brightest sunlit material that should keep its texture.
    level : float
        Its linear display value (before the sRGB curve).
    """
    e = day.irradiance + np.pi * day.sky_radiance     # W/m² per channel on a sun-facing surface
    radiance = albedo * float(e @ LUMINANCE) / np.pi
    return level / radiance


def _daylight_of(module, **options):
    """The Daylight of a procedural daylight scene with its default options (and ``options``)."""
    from ..scenes.procedural import solar

    o = {**module.DEFAULTS, **options}
    scene = module.options(o)
    return solar.daylight(scene["date"], scene["time"], scene["latitude"], scene["longitude"],
                          scene["utc_offset"], scene.get("turbidity", 2.2), scene=module.NAME)


def mies_exposure():
    """The one exposure of both Mies house images: the sunlit travertine (0.62) at 3 pm."""
    from ..scenes.procedural import mies

    return sunlit_exposure(_daylight_of(mies, time="15:00"), 0.62)


def matterhorn_exposure():
    """The Little Matterhorn's exposure: sunlit snow (0.86) just below white."""
    from ..scenes.procedural import matterhorn

    return sunlit_exposure(_daylight_of(matterhorn), 0.86, level=0.95)


#: Final gathering rays of the daylight renders: sun and sky are direct light there, the
#: indirect term is a small part of the image, and half the default's rays halve the cost
#: of a 1024 px render.
DAYLIGHT_GATHER_RAYS = 128


def _render_wide(scene, out_path, quality, aspect, final_width, exposure, **counts):
    width, height = _wide(quality, aspect, final_width)
    if quality == "final":
        counts.setdefault("gather_rays", DAYLIGHT_GATHER_RAYS)
    result, photons = render_scene(scene, quality, size=width, height=height, **showcase(quality, **counts))
    _save_render(out_path, result.image, exposure)
    return result, photons


#: The fractal Box's irradiance cache error bound. Ward's weight
#: ``1 / (|x − x_i| / R_i + √(1 − n · n_i))`` must exceed ``1 / a``: on walls whose triangles
#: face every which way, the default a = 0.2 accepts no record across a crease of more
#: than 16° (even at the record itself), and the cache made a record for most eye samples
#: (81 134 of them at 256², 218 CPU seconds; at 192², a = 0.5: 20 418 records and 80 s,
#: a = 1: 6 294 and 39 s). With a = 1 a record serves its neighbours across creases of up
#: to 90°, less the farther they are; the indirect light on the rough walls shows no blotch.
FRACTAL_BOX_CACHE = dict(cache_a=1.0)


def make_fractal_box(out_path, quality="final"):
    """The Box with fractal walls (655 362 triangles), 200 000 global and 50 000 caustic
    photons, 1024² at final quality.

    Returns
    -------
    dict
        ``photons``, ``seconds``, ``size`` (width, height) in pixels and ``triangles`` (the
        scene's, fewer at draft quality).
    """
    with timer() as t:
        scene = _load("fractal_box", quality)
        result, photons = render_scene(scene, quality, size=showcase_size(quality),
                                       **showcase(quality, n_global=200_000, n_caustic=50_000,
                                                  **FRACTAL_BOX_CACHE))
        _save_render(out_path, result.image)
    return {"photons": photons, "seconds": t["seconds"], "size": result.image.shape[1::-1],
            "triangles": int(len(scene.triangles))}


def make_fractal_box_cost(out_path, quality="final", rows=None, others=None):
    """Photon-tracing cost against triangle count: the Box and fractal Boxes of growing
    resolution, the same photons traced through each (``photon_cost_by_triangles``).

    Left: trace time of the global pass against triangles. Right: the cost of one photon
    ray, which grows only slowly (logarithmically, through the BVH) with the geometry: the
    illumination representation is decoupled from the geometry.

    Parameters
    ----------
    out_path, quality
        As every figure function (:mod:`.common`).
    rows : list of dict, optional
        Rows already measured by ``photon_cost_by_triangles`` (``photonlab bench scenes``
        passes its own); measured here otherwise.
    others : list of dict, optional
        Rows of other scenes (``trace_cost``) drawn as separate points on the right; by
        default the Little Matterhorn and the Mies house are measured (coarser at draft
        quality).

    Returns
    -------
    dict
        ``photons`` (photons per scene), ``seconds``, ``rows`` and ``others`` (the benchmark's
        rows).
    """
    import os

    from ..tracing_cost import photon_cost_by_triangles

    if quality == "final":
        kwargs = dict(resolutions=(10, 32, 100, 200), n_photons=100_000, repeats=3)
    else:
        kwargs = dict(resolutions=(4, 16, 48), n_photons=5_000, repeats=1)
    with timer() as t:
        if rows is None:
            rows = photon_cost_by_triangles(**kwargs)
        if others is None:
            from ..tracing_cost import trace_cost

            others = [trace_cost(name, lambda name=name: _load(name, quality), kwargs["n_photons"], kwargs["repeats"])
                      for name in ("matterhorn", "mies")]
        n_photons, repeats = rows[0]["photons"], rows[0]["repeats"]
        tri = np.array([r["triangles"] for r in rows], dtype=float)
        secs = np.array([r["seconds"] for r in rows])
        us = np.array([r["us_per_ray"] for r in rows])
        fig = new_figure(12.3, 5.0)
        fig.suptitle(f"Tracing {n_photons:,} global photons through ever more triangles "
                     f"(median of {repeats} runs, {os.cpu_count()} cores)", fontsize=17)
        for i, (y, label, title) in enumerate((
                (secs, "trace time (s)", "photon tracing time"),
                (us, "µs per photon ray", "cost of one photon ray"))):
            ax = fig.add_subplot(1, 2, i + 1)
            ax.plot(tri, y, "o-", color=COLORS["reflected"] if i == 0 else COLORS["specular"], lw=2, ms=7)
            for x_, y_, r in zip(tri, y, rows):
                tag = "Box" if r["scene"] == "box" else f"res {r['scene'].split('=')[-1]}"
                ax.annotate(tag, (x_, y_), textcoords="offset points", xytext=(4, 7), fontsize=14)
            top = y.max()
            if i == 1 and rows[0]["scene"] == "box":
                ax.axhline(us[0], color="0.4", ls="--", lw=1)
                ax.annotate("the Box (no BVH)", (tri.min() / 1.8, us[0]), textcoords="offset points",
                            xytext=(0, -18), fontsize=14, color="0.3")
            if i == 1 and others:
                ox = [r["triangles"] for r in others]
                oy = [r["us_per_ray"] for r in others]
                ax.plot(ox, oy, "D", color=COLORS["transmitted"], ms=7, label="daylight scenes")
                for x_, y_, r in zip(ox, oy, others):
                    ax.annotate(r["scene"].replace("_", " "), (x_, y_), textcoords="offset points",
                                xytext=(-6, -18), ha="right", fontsize=14, color=COLORS["transmitted"])
                ax.legend(loc="upper left", fontsize=14)
                top = max(top, max(oy))
            ax.set_xscale("log")
            ax.set_xlim(tri.min() / 2, max([tri.max()] + [r["triangles"] for r in others or ()]) * 4)
            ax.set_ylim(0, top * 1.25)
            ax.set_xlabel("triangles (log scale)")
            ax.set_ylabel(label)
            ax.set_title(title, fontsize=15)
            ax.grid(True, which="both", alpha=0.3)
        # supxlabel, not fig.text: the constrained layout makes room for it.
        fig.supxlabel(f"{tri[0]:,.0f} → {tri[-1]:,.0f} triangles (×{tri[-1] / tri[0]:,.0f}): "
                      f"{us[-1] / us[0]:.1f}× the cost per photon ray", fontsize=15)
        save_figure(fig, out_path, quality)
    keys = ("scene", "triangles", "seconds", "us_per_ray")
    return {"photons": {"global": n_photons}, "seconds": t["seconds"],
            "rows": [{k: r[k] for k in keys} for r in rows],
            "others": [{k: r[k] for k in keys} for r in others or ()]}


def make_matterhorn(out_path, quality="final"):
    """The Little Matterhorn: a fractal mountain landscape in afternoon sun and sky light.

    Returns
    -------
    dict
        As :func:`make_fractal_box`.
    """
    with timer() as t:
        scene = _load("matterhorn", quality)
        result, photons = _render_wide(scene, out_path, quality, MATTERHORN_ASPECT, SHOWCASE_WIDTH,
                                       matterhorn_exposure(), n_global=200_000, n_caustic=0)
    return {"photons": photons, "seconds": t["seconds"], "size": result.image.shape[1::-1],
            "triangles": int(len(scene.triangles))}


def _sun(scene):
    """Elevation (degrees) and RGB irradiance of the scene's sun."""
    from ..scenes.model import SunLight

    sun = next(light for light in scene.lights if isinstance(light, SunLight))
    elevation = float(np.degrees(np.arcsin(-sun.direction[1] / np.linalg.norm(sun.direction))))
    return elevation, np.asarray(sun.irradiance, dtype=float)


#: Caustic photons of the Mies house and the photons per caustics estimate. Inside the
#: glass room the sun and the sky arrive only through the panes (L S+ D): the onyx wall
#: and the floor are lit by the caustics map. The 2 400 of 50 000 caustic photons that
#: reach the onyx wall, 60 per estimate, drew blotches a foot wide on it; 125 per
#: estimate still mottled it, 200 lit it evenly (an estimate's noise is about 1/√k,
#: whatever the photon count; the photon count sets the size of its blotches). 160 per
#: estimate from 500 000 photons (the disc of 200 from 600 000) cost a third less than
#: 200 (14.7 s against 21.8 s of CPU on 310 000 hits) and fewer photons to trace.
MIES_CAUSTIC = dict(n_caustic=500_000, caustic_k=160, caustic_filter="none")
#: Final gathering rays of the Mies house (not :data:`DAYLIGHT_GATHER_RAYS`): the indirect
#: term is 6 % of its image at 6 pm, and 96 rays per cache record keep it smooth.
MIES_GATHER_RAYS = 96


def _make_mies(out_path, quality, time_of_day):
    from ..render.direct import shadowed_fraction
    from ..scenes.procedural.mies import ground_points, sun_only

    with timer() as t:
        scene = _load("mies", quality, time=time_of_day)
        result, photons = _render_wide(scene, out_path, quality, MIES_ASPECT, SHOWCASE_WIDTH, mies_exposure(),
                                       n_global=200_000, gather_rays=MIES_GATHER_RAYS, **MIES_CAUSTIC)
    elevation, rgb = _sun(scene)
    image = result.image.reshape(-1, 3).astype(float)
    return {"photons": photons, "seconds": t["seconds"], "size": result.image.shape[1::-1],
            "sun_elevation_deg": round(elevation, 1), "sun_rgb": [round(float(c), 1) for c in rgb],
            "red_over_blue": round(float(image[:, 0].mean() / image[:, 2].mean()), 3),
            "shadowed_fraction": round(float(shadowed_fraction(sun_only(scene), *ground_points())), 3)}


def make_mies_3pm(out_path, quality="final"):
    """The Mies house, a modernist glass pavilion, in the sun and sky of 3 pm at the
    September equinox (the scene's default date, 2026-09-22).

    Returns
    -------
    dict
        ``photons``, ``seconds``, ``size``, the sun's ``sun_elevation_deg`` and ``sun_rgb``,
        the image's ``red_over_blue`` (mean linear red over mean blue, how warm it is) and
        ``shadowed_fraction`` (of the ground around the house).
    """
    return _make_mies(out_path, quality, "15:00")


def make_mies_6pm(out_path, quality="final"):
    """The Mies house at 6 pm the same day: a lower, dimmer, redder sun (9° high, from
    the west-south-west) on the house's front and longer shadows, under the same exposure.

    Returns
    -------
    dict
        As :func:`make_mies_3pm`.
    """
    return _make_mies(out_path, quality, "18:00")
