"""Figures of the slides "Diffuse point light" and "Example: Diffuse square light".

Every photon drawn comes from the framework's own emission stages
(:func:`photonlab.stages.emission.point_emission`, :func:`~photonlab.stages.emission.square_emission`),
the functions the tracer calls: the figures show what the code does, not an idealised sketch.
"""

from __future__ import annotations

import numpy as np

from .common import COLORS, new_figure, preset, save_figure, timer


def _counts(quality):
    """Photons drawn as rays, and photons used for the histograms."""
    scale = preset(quality)["diagram_scale"]
    return int(300 * max(scale, 0.6)), int(200_000 * scale)


def make_point_light(out_path, quality="final"):
    """Photon directions from a diffuse point light, by the slide's rejection sampling.

    Three panels: the photons leaving the light in 3D; the slide's loop (candidates uniform
    in the cube ``[-1, 1]³``, kept inside the unit sphere); and histograms showing that the
    kept directions are uniform over the sphere (flat in ``cos θ`` and in ``φ``).

    Returns
    -------
    dict
        ``photons`` (photons emitted for the figure) and ``seconds``.
    """
    import mpl_toolkits.mplot3d  # noqa: F401  (registers the 3d projection)

    from ..stages.emission import point_emission

    n_rays, n_hist = _counts(quality)
    with timer() as t:
        rng = np.random.default_rng(1)
        flux = np.array([100.0, 100.0, 100.0])
        origin, direction, power = point_emission(np.zeros(3), flux, n_rays, rng)
        _, d_hist, _ = point_emission(np.zeros(3), flux, n_hist, rng)

        fig = new_figure(9.6, 3.6)
        fig.suptitle(f"Diffuse point light: {n_rays} photons of $\\Phi/N$ = {power[0, 0]:.3g} W each "
                     f"($\\Phi$ = {flux[0]:.0f} W)", fontsize=17)
        ax = fig.add_subplot(1, 3, 1, projection="3d")
        # Each photon as a segment from the light to the unit sphere, coloured by height so
        # the 3D distribution reads on a flat page.
        seg_color = _height_colors(direction[:, 2])
        for d, c in zip(direction, seg_color):
            ax.plot([0, d[0]], [0, d[1]], [0, d[2]], color=c, lw=0.6, alpha=0.55)
        ax.scatter(*direction.T, c=seg_color, s=6, depthshade=False)
        ax.scatter([0], [0], [0], color=COLORS["light"], s=120, edgecolor="k", zorder=5)
        _frame_3d(fig, ax, "photons leaving the light\n(colour: height z)", aspect=(1, 1, 1), xy_lim=(-1, 1),
                  z_lim=(-1, 1), z_ticks=[-1, 0, 1])

        # The slide's loop, drawn: the same draws as rejection_sphere makes (2·random() − 1
        # per coordinate), with the test x² + y² + z² ≤ 1 that keeps a candidate.
        ax = fig.add_subplot(1, 3, 2)
        cand = 2.0 * rng.random((8000, 3)) - 1.0
        inside = (cand**2).sum(axis=1) <= 1.0
        # A thin slab of the cube: a projection of all of it would show rejected points
        # (outside the ball in z) inside the circle.
        slab = np.abs(cand[:, 2]) < 0.12
        ax.scatter(*cand[slab & ~inside, :2].T, s=8, color=COLORS["absorbed"], alpha=0.6,
                   label="rejected")
        ax.scatter(*cand[slab & inside, :2].T, s=8, color=COLORS["reflected"], alpha=0.8, label="kept")
        circle = np.linspace(0, 2 * np.pi, 200)
        ax.plot(np.cos(circle), np.sin(circle), color="k", lw=1)
        ax.plot([-1, 1, 1, -1, -1], [-1, -1, 1, 1, -1], color="k", lw=1, ls=":")
        ax.set_aspect("equal")
        ax.set_xlim(-1.15, 1.15)
        ax.set_ylim(-1.15, 1.6)
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_title(f"rejection sampling: kept\n{inside.mean():.1%} (π/6 = {np.pi / 6:.1%})", fontsize=14)
        ax.legend(loc="upper center", ncol=2, fontsize=14, frameon=False, handletextpad=0.1, columnspacing=0.6)

        ax = fig.add_subplot(1, 3, 3)
        phi = np.arctan2(d_hist[:, 1], d_hist[:, 0]) / np.pi
        bins = np.linspace(-1, 1, 41)
        ax.hist(d_hist[:, 2], bins=bins, density=True, histtype="step", lw=2, color=COLORS["reflected"],
                label="z = cos θ")
        ax.hist(phi, bins=bins, density=True, histtype="step", lw=2, color=COLORS["specular"], label="φ / π")
        ax.axhline(0.5, color="k", ls="--", lw=1, label="uniform: 1/2")
        ax.set_ylim(0, 0.75)
        ax.set_xlabel("value")
        ax.set_ylabel("density")
        ax.set_title(f"{n_hist:,} directions:\nuniform over the sphere", fontsize=14)
        ax.legend(loc="lower center", ncol=1, fontsize=14, frameon=False, handlelength=1.2)
        save_figure(fig, out_path, quality)
    return {"photons": n_rays + n_hist, "seconds": t["seconds"]}


def make_square_light(out_path, quality="final"):
    """Photons leaving a diffuse square light: uniform position, cosine-weighted direction.

    Three panels: the photons in 3D leaving a ceiling light downwards; their start points on
    the square (uniform); and the histogram of their angle to the normal against the cosine
    law ``p(θ) = sin 2θ`` (and, dashed, the uniform hemisphere ``sin θ`` it is not).

    Returns
    -------
    dict
        ``photons`` and ``seconds``.
    """
    import mpl_toolkits.mplot3d  # noqa: F401

    from ..stages.emission import square_emission

    n_rays, n_hist = _counts(quality)
    with timer() as t:
        rng = np.random.default_rng(2)
        # A 1 × 1 ceiling light at height 1 facing down: edge_u × edge_v = -z.
        corner = np.array([-0.5, -0.5, 1.0])
        edge_u, edge_v = np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0])
        flux = np.array([50.0, 50.0, 50.0])
        origin, direction, power = square_emission(corner, edge_u, edge_v, flux, n_rays, rng)
        o_hist, d_hist, _ = square_emission(corner, edge_u, edge_v, flux, n_hist, rng)

        fig = new_figure(10.8, 3.95)
        fig.suptitle(f"Diffuse square light: {n_rays} photons of $\\Phi/N$ = {power[0, 0]:.3g} W each "
                     f"($\\Phi$ = {flux[0]:.0f} W)", fontsize=17)
        ax = fig.add_subplot(1, 3, 1, projection="3d")
        sq = corner + np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]]) @ np.stack([edge_u, edge_v])
        ax.plot(*sq.T, color="k", lw=1.5)
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        ax.add_collection3d(Poly3DCollection([sq[:4]], facecolor=COLORS["light"], alpha=0.6, edgecolor="k"))
        length = 0.95
        end = origin + length * direction
        cos_t = -direction[:, 2]
        colors = _height_colors(cos_t * 2 - 1)
        for a, b, c in zip(origin, end, colors):
            ax.plot([a[0], b[0]], [a[1], b[1]], [a[2], b[2]], color=c, lw=0.6, alpha=0.6)
        ax.scatter(*origin.T, s=4, color="k")
        ax.view_init(elev=18, azim=-60)
        _frame_3d(fig, ax, "photons leaving the light\n(colour: cos θ, yellow = 1)", aspect=(1.4, 1.4, 1),
                  xy_lim=(-1.2, 1.2), z_lim=(0.0, 1.05), z_ticks=[0, 0.5, 1])

        ax = fig.add_subplot(1, 3, 2)
        shown = o_hist[:2000]
        ax.scatter(shown[:, 0], shown[:, 1], s=3, color=COLORS["reflected"])
        ax.plot(sq[:, 0], sq[:, 1], color="k", lw=1)
        ax.set_aspect("equal")
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_title("2,000 start points:\nuniform on the square", fontsize=14)

        ax = fig.add_subplot(1, 3, 3)
        theta = np.degrees(np.arccos(np.clip(-d_hist[:, 2], -1, 1)))
        bins = np.linspace(0, 90, 46)
        ax.hist(theta, bins=bins, density=True, histtype="stepfilled", color=COLORS["reflected"], alpha=0.45,
                label=f"{n_hist:,} photons")
        th = np.linspace(0, 90, 200)
        r = np.radians(th)
        ax.plot(th, np.sin(2 * r) * np.pi / 180, color="k", lw=2, label="cosine law sin 2θ")
        ax.plot(th, np.sin(r) * np.pi / 180, color="k", lw=1, ls="--", label="uniform: sin θ")
        ax.set_xlabel("angle to the normal θ (°)")
        ax.set_ylabel("density (per degree)")
        ax.set_title("directions: cosine-weighted", fontsize=14)
        ax.legend(fontsize=14, frameon=False, loc="upper left", handlelength=1.2)
        ax.set_ylim(0, 0.036)
        save_figure(fig, out_path, quality)
    return {"photons": n_rays + n_hist, "seconds": t["seconds"]}


def _frame_3d(fig, ax, title, aspect, xy_lim, z_lim, z_ticks):
    """Box, limits, ticks, axis names and title of the 3D panel of photons leaving the light."""
    ax.set_box_aspect(aspect)
    ax.set_xlim(*xy_lim)
    ax.set_ylim(*xy_lim)
    ax.set_zlim(*z_lim)
    ax.set_xticks([-1, 0, 1])
    ax.set_yticks([-1, 0, 1])
    ax.set_zticks(z_ticks)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")
    fig.get_layout_engine().set(wspace=0.12)
    ax.set_title(title, fontsize=14)


def _height_colors(z):
    """RGBA colours for values in [-1, 1] from a perceptually uniform colour map."""
    from matplotlib import colormaps

    return colormaps["viridis"]((np.asarray(z) + 1) / 2)
