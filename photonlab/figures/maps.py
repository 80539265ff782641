"""Figures of the photon maps themselves: the slides "Practical two-pass photon mapping"
(the global and the caustics map side by side) and "Box: Global Photons" (a 3D view).

The photons are traced by :func:`photonlab.tracer.trace_photons` in the Box, the scene the
lecture's pictures show.
"""

from __future__ import annotations

import numpy as np

from ..geometry import scene_geometry

from pathlib import Path

from .common import fit_png, new_figure, preset, project, save_figure, timer


def _visible_photons(scene, positions):
    """Which photons the camera sees directly (nothing in front of them).

    One ray per photon from the camera: a photon is visible if the ray's first hit is (up
    to a small tolerance) at the photon. Without the test, photons on the floor behind the
    mirror ball would show through it.
    """
    cam = np.asarray(scene.camera.position, dtype=float)
    to = positions - cam
    dist = np.linalg.norm(to, axis=1)
    direction = to / dist[:, None]
    hit = scene_geometry(scene).intersect(np.broadcast_to(cam, positions.shape).copy(), direction)
    return hit.t >= dist - 2e-3 * scene.scale


def make_two_maps(out_path, quality="final"):
    """The Box's global photon map and caustics photon map side by side.

    Each photon is drawn where the camera sees it (projected with the scene's camera,
    hidden photons left out), coloured by its RGB power. The global map covers every
    diffuse surface; the caustics map (``L S+ D`` paths) gathers under the glass ball and
    where the mirror ball throws light.

    Returns
    -------
    dict
        ``photons`` (``{"global": n, "caustic": m}``) and ``seconds``.
    """
    from ..scenes import load_scene
    from ..tracer import trace_photons
    from ..viewer import photon_colors

    p = preset(quality)
    n_global, n_caustic = p["n_global"], p["n_caustic"]
    with timer() as t:
        scene = load_scene("box")
        maps = trace_photons(scene, n_global, n_caustic, rng=7)
        size = 512
        # Fewer pixels than the other diagrams: a cloud of points compresses badly, and
        # at 150 dpi the PNG would pass 1 MB.
        dpi = 160 if quality == "final" else p["dpi"]
        # Designed at its slide size (beside the slide's bullets): titles stay 14 pt.
        fig = new_figure(7.2, 4.6)
        fig.patch.set_facecolor("black")
        for i, (name, m, point) in enumerate((("global photon map", maps.global_map, 0.35),
                                               ("caustics photon map", maps.caustic_map, 0.6))):
            ax = fig.add_subplot(1, 2, i + 1)
            ax.set_facecolor("black")
            vis = _visible_photons(scene, m.position)
            xy, inside = project(scene.camera, m.position, size, size)
            sel = vis & inside
            colors = photon_colors(m.power[sel]) / 255.0
            # Point area scales with the figure's resolution, and inversely with the number
            # of photons: a draft map of a tenth of the photons keeps the same coverage.
            n_ref = 200_000 if i == 0 else 50_000
            area = point * 1.45 * (dpi / 100) ** 2 * min(n_ref / max(len(m), 1), 20.0) * (100 / dpi) ** 2
            ax.scatter(xy[sel, 0], xy[sel, 1], s=area, c=colors, marker=".", linewidths=0)
            ax.set_xlim(0, size)
            ax.set_ylim(size, 0)
            ax.set_aspect("equal")
            ax.set_xticks([])
            ax.set_yticks([])
            ax.set_title(f"{name}\n{len(m):,} photons", color="white", fontsize=15)
        save_figure(fig, out_path, quality, dpi=dpi, facecolor="black")
    return {"photons": {"global": len(maps.global_map), "caustic": len(maps.caustic_map)},
            "seconds": t["seconds"]}


def make_box_global_photons(out_path, quality="final"):
    """The Box's global photons in a 3D view (pyvista, off screen), coloured by power.

    Returns
    -------
    dict
        ``photons`` and ``seconds``.
    """
    from ..scenes import load_scene
    from ..tracer import PhotonMaps, StoredPhotons, trace_photons
    from ..viewer import photon_plotter

    p = preset(quality)
    n_global = p["n_global"] if quality == "draft" else 200_000
    size = p["view_size"]
    with timer() as t:
        scene = load_scene("box")
        traced = trace_photons(scene, n_global, 0, rng=7)
        maps = PhotonMaps(traced.global_map, StoredPhotons.empty(), traced.scene_name, traced.bounces,
                          rays=traced.rays)
        plotter = photon_plotter(scene, maps, off_screen=True, window_size=(size, size))
        try:
            # The slide shows the global map only: drop the label of the (empty) caustics
            # map, the second legend line after the title.
            plotter.remove_actor("label2")
            Path(out_path).parent.mkdir(parents=True, exist_ok=True)
            plotter.screenshot(str(out_path))
            fit_png(out_path)
        finally:
            plotter.close()
    return {"photons": {"global": len(maps.global_map)}, "seconds": t["seconds"]}
