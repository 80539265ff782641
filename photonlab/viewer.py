"""3D view of photon maps in their scene (``photonlab show``), drawn with pyvista.

The view is for looking at *where* photons landed and *how much* power they carry: the scene
is drawn plainly (walls in their diffuse albedo, mirrors grey, glass see-through, the area
light as a bright quad) and the photons on top of it as small spheres coloured by their RGB
power. Caustic photons are drawn larger and in their own hue (their brightness shows their
power), and labels name the maps and count their photons.

pyvista (and VTK behind it) is imported inside the functions only: importing it costs about
a second, and ``import photonlab`` or ``photonlab --help`` must not pay for it.
"""

from __future__ import annotations

import os
import sys
import warnings
from pathlib import Path

import numpy as np

from .errors import PhotonlabError

#: Colours of the scene's non-diffuse surfaces and of the recorded paths.
MIRROR_COLOR = (0.78, 0.80, 0.83)
GLASS_COLOR = (0.80, 0.90, 1.00)
GLASS_OPACITY = 0.22
PATH_COLORS = {"global": (1.0, 0.85, 0.25), "caustic": (0.2, 0.95, 1.0)}
#: The colour of a map's label when its photons are coloured by their RGB power.
LEGEND_COLORS = {"global": (1.0, 0.8, 0.5), "caustic": (1.0, 0.8, 0.5)}
#: The hue caustic photons are drawn in by default (see :func:`photon_plotter`).
CAUSTIC_TINT = (0.3, 0.85, 1.0)
BACKGROUND = (0.08, 0.08, 0.10)
#: Photon colours are ``(power / p99) ** PHOTON_GAMMA``: a mild gamma lifts the photons that
#: lost most of their power in a few bounces out of the dark.
PHOTON_GAMMA = 0.6


def _subsample(n, max_photons, seed=0):
    """Indices of at most ``max_photons`` of ``n`` photons, sorted, the same on every call.

    A fixed seed makes two views of the same file (or a figure and its re-render) show the
    same photons.
    """
    if n <= max_photons:
        return np.arange(n)
    return np.sort(np.random.default_rng(seed).choice(n, size=max_photons, replace=False))


def photon_colors(power, tint=None, gamma=PHOTON_GAMMA):
    """RGB colours (uint8) that show the photons' power.

    Photon powers span orders of magnitude and have no natural unit, so they are normalised
    per map: divided by the 99th percentile of the brightest channel (a few very bright
    photons must not make all others black), clipped to 1, and lifted by a mild gamma.

    Parameters
    ----------
    power : ndarray of shape (n, 3)
        RGB photon power.
    tint : (3,) floats in [0, 1], optional
        Draw every photon in this hue, with a brightness that shows its power (from 30 %
        for the dimmest to 100 % at the percentile), instead of in its own RGB colour.
    gamma : float
        Exponent applied after normalising.

    Returns
    -------
    ndarray of shape (n, 3) uint8
    """
    power = np.asarray(power, dtype=float).reshape(-1, 3)
    if not len(power):
        return np.zeros((0, 3), dtype=np.uint8)
    peak = power.max(axis=1)
    scale = np.percentile(peak, 99)
    if not scale > 0:
        scale = peak.max() if peak.max() > 0 else 1.0
    if tint is None:
        rgb = np.clip(power / scale, 0.0, 1.0) ** gamma
    else:
        level = np.clip(peak / scale, 0.0, 1.0) ** gamma
        rgb = np.outer(0.3 + 0.7 * level, np.clip(np.asarray(tint, dtype=float), 0.0, 1.0))
    return np.round(255 * rgb).astype(np.uint8)


def _point_size(n_total, window_size):
    """Pixel size of the photon spheres: small when the view is crowded, larger when sparse.

    The size keeps the area the photons cover roughly constant (about a third of the window
    for the number of photons drawn), within 1.5..7 px.
    """
    area = float(window_size[0] * window_size[1])
    return float(np.clip(np.sqrt(0.35 * area / max(n_total, 1)), 1.5, 7.0))


def _triangle_groups(scene):
    """Split the scene's triangles into groups drawn alike.

    Returns a list of ``(kind, wall, triangles, colors)`` with ``kind`` in ``"diffuse"``,
    ``"mirror"``, ``"glass"``; ``wall`` is True for triangles on the scene's bounding box
    (the walls of a room), oriented to face its inside. Triangles of an area light's own
    surface are left out: the light is drawn as its own emissive quad.
    """
    from .scenes.model import SquareLight

    tris = np.asarray(scene.triangles, dtype=float).reshape(-1, 3, 3)
    if not len(tris):
        return []
    mats = scene.materials
    mat = np.asarray(scene.triangle_material)
    keep = np.ones(len(tris), dtype=bool)
    tol = 1e-3 * scene.scale
    for light in scene.lights:
        if isinstance(light, SquareLight) and light.name in scene.objects:
            # The loader adds the light's quad as an object of the light's name; skip those
            # triangles only if they really lie in the light's plane (a wall could share
            # the name).
            in_obj = np.asarray(scene.triangle_object) == scene.objects.index(light.name)
            dist = np.abs((tris - light.corner) @ light.normal).max(axis=1)
            keep &= ~(in_obj & (dist < tol))

    # Walls: every vertex on one face of the scene's bounding box. They get back-face
    # culling so that, seen from outside the room, a wall between the camera and the inside
    # (a closed front, a side wall when orbiting) disappears instead of hiding the photons.
    lo, hi = scene.bounds
    wall = np.zeros(len(tris), dtype=bool)
    for axis in range(3):
        for bound in (lo[axis], hi[axis]):
            wall |= (np.abs(tris[:, :, axis] - bound) < 0.01 * scene.scale).all(axis=1)
    # Culling keeps the side a triangle's vertex order calls its front; the scene format
    # does not fix the winding, so orient walls to face the room's centre.
    center = 0.5 * (lo + hi)
    normal = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    flip = wall & (np.einsum("ij,ij->i", normal, center - tris.mean(axis=1)) < 0)
    tris = tris.copy()
    tris[flip] = tris[flip][:, ::-1]

    glass = mats.is_dielectric[mat]
    mirror = ~glass & ~mats.is_diffuse[mat]
    groups = []
    for kind, sel in (("diffuse", ~glass & ~mirror), ("mirror", mirror), ("glass", glass)):
        for is_wall in (True, False):
            idx = np.flatnonzero(keep & sel & (wall == is_wall))
            if len(idx):
                colors = np.clip(mats.diffuse[mat[idx]], 0.0, 1.0)
                groups.append((kind, is_wall, tris[idx], colors))
    return groups


def _add_scene(plotter, scene):
    """Draw the scene's surfaces and lights into ``plotter``."""
    import pyvista as pv

    from .scenes.model import PointLight, SpotLight, SquareLight, SunLight

    # Lit surfaces look flat without specular highlights; mirrors and glass get strong ones
    # so that they read as shiny even without reflections.
    styles = {
        "diffuse": dict(ambient=0.25, diffuse=0.75, specular=0.0),
        "mirror": dict(color=MIRROR_COLOR, ambient=0.2, diffuse=0.5, specular=1.0, specular_power=60,
                       smooth_shading=True),
        # Only the glass's front faces: a translucent closed surface drawn with both sides
        # blends them in arbitrary order and flickers.
        "glass": dict(color=GLASS_COLOR, opacity=GLASS_OPACITY, ambient=0.2, diffuse=0.4, specular=1.0,
                      specular_power=80, smooth_shading=True, culling="back"),
    }
    for kind, is_wall, tris, colors in _triangle_groups(scene):
        n = len(tris)
        faces = np.hstack([np.full((n, 1), 3), np.arange(3 * n).reshape(n, 3)]).ravel()
        mesh = pv.PolyData(tris.reshape(-1, 3), faces)
        kwargs = dict(styles[kind])
        if kind == "diffuse":
            mesh.cell_data["albedo"] = np.round(255 * colors).astype(np.uint8)
            kwargs.update(scalars="albedo", rgb=True)
        if is_wall:
            kwargs["culling"] = "back"
        elif kind == "glass":
            # Glass triangles need not be closed or consistently wound: draw both sides.
            kwargs.pop("culling")
        plotter.add_mesh(mesh, show_scalar_bar=False, **kwargs)

    mats = scene.materials
    for center, radius, m in zip(scene.sphere_center, scene.sphere_radius, scene.sphere_material):
        sphere = pv.Sphere(radius=float(radius), center=center, theta_resolution=64, phi_resolution=48)
        if mats.is_dielectric[m]:
            # A faint outline: translucent glass alone nearly vanishes against the walls.
            kwargs = dict(styles["glass"], silhouette=dict(color=GLASS_COLOR, line_width=1.5, opacity=0.7))
        elif mats.is_diffuse[m]:
            kwargs = dict(styles["diffuse"], color=tuple(np.clip(mats.diffuse[m], 0, 1)), smooth_shading=True)
        else:
            kwargs = dict(styles["mirror"])
        plotter.add_mesh(sphere, **kwargs)

    size = 0.01 * scene.scale
    for light in scene.lights:
        if isinstance(light, SquareLight):
            # Lighting off makes the quad a flat, full-brightness colour: it reads as
            # emitting. It sits a hair in front of the ceiling so the two do not z-fight.
            verts = light.vertices + 2e-3 * scene.scale * light.normal
            quad = pv.PolyData(verts, np.array([4, 0, 1, 2, 3]))
            plotter.add_mesh(quad, color=_emission_color(light.radiance), lighting=False)
            plotter.add_mesh(quad.extract_all_edges(), color="white", line_width=2, lighting=False)
        elif isinstance(light, (PointLight, SpotLight)):
            ball = pv.Sphere(radius=size, center=light.position)
            plotter.add_mesh(ball, color=_emission_color(light.flux), lighting=False)
            if isinstance(light, SpotLight):
                plotter.add_mesh(pv.Arrow(start=light.position, direction=light.axis, scale=10 * size),
                                 color=_emission_color(light.flux), lighting=False)
        elif isinstance(light, SunLight):
            # The sun has no position: an arrow from outside the scene shows its direction.
            c, r = scene.bounding_sphere
            start = c - 1.3 * r * light.direction
            plotter.add_mesh(pv.Arrow(start=start, direction=light.direction, scale=0.4 * r),
                             color=_emission_color(light.irradiance), lighting=False)


def _emission_color(rgb):
    """A bright colour with the hue of an RGB emission (its brightest channel at 1)."""
    rgb = np.asarray(rgb, dtype=float)
    if not rgb.max() > 0:
        return (1.0, 1.0, 1.0)
    # Halfway to white: a light of (17, 12, 4) should look warm white, not orange.
    return tuple(0.5 + 0.5 * rgb / rgb.max())


def _set_camera(plotter, scene):
    """Look through the scene's camera, or from in front of the scene if it has none."""
    cam = scene.camera
    if cam is not None:
        position = np.asarray(cam.position, dtype=float)
        plotter.camera.position = tuple(position)
        plotter.camera.focal_point = tuple(position + np.asarray(cam.direction, dtype=float))
        plotter.camera.up = tuple(cam.up)
        plotter.camera.view_angle = float(cam.fov_y_deg)
    else:
        # No camera: look at the scene's centre from -z, slightly from above, far enough
        # back that its bounding sphere fills about the window's height.
        center, radius = scene.bounding_sphere
        direction = np.array([0.15, -0.25, 1.0])
        direction /= np.linalg.norm(direction)
        angle = 40.0
        distance = radius / np.sin(np.radians(angle / 2))
        plotter.camera.position = tuple(center - distance * direction)
        plotter.camera.focal_point = tuple(center)
        plotter.camera.up = (0.0, 1.0, 0.0)
        plotter.camera.view_angle = angle
    plotter.reset_camera_clipping_range()


def photon_plotter(scene, maps, paths=False, max_photons=200_000, off_screen=True,
                   window_size=(1024, 768), caustic_tint=CAUSTIC_TINT):
    """A pyvista plotter showing the photons of ``maps`` in ``scene``.

    Parameters
    ----------
    scene : Scene or str
        The scene the photons were traced in, or a built-in scene name or scene file path.
    maps : PhotonMaps
        The photon maps, from :func:`photonlab.tracer.trace_photons` or
        :func:`photonlab.io.load_photon_maps`.
    paths : bool
        Also draw the recorded photon paths (``maps.paths``) as lines. If there are none, a
        warning says how to record them.
    max_photons : int
        Photons drawn per map at most; larger maps are subsampled with a fixed seed.
    off_screen : bool
        Render without a window (for screenshots).
    window_size : (int, int)
        Width and height in pixels.
    caustic_tint : (3,) floats or None
        The hue of the caustic photons, whose brightness then shows their power; ``None``
        colours them by their RGB power like the global photons.

    Returns
    -------
    pyvista.Plotter
        Call ``.show()`` or ``.screenshot(path)`` on it, then ``.close()``.
    """
    from .scenes import load_scene

    scene = load_scene(scene)
    if int(max_photons) < 1:
        from .errors import OptionError

        raise OptionError(f"max_photons must be at least 1, got {max_photons}")
    pv = _import_pyvista()

    with _quiet_vtk_if_headless(off_screen):
        plotter = pv.Plotter(off_screen=off_screen, window_size=tuple(int(s) for s in window_size))
    # No depth peeling: VTK draws translucent meshes after all opaque ones, which is all the
    # glass needs (photons behind it show through), and depth peeling silently drops
    # translucent meshes on some headless (EGL) drivers.
    plotter.set_background(BACKGROUND)
    _add_scene(plotter, scene)

    chosen, actors = {}, {}
    for name, m in (("global", maps.global_map), ("caustic", maps.caustic_map)):
        chosen[name] = (m, _subsample(len(m), int(max_photons)))
    n_drawn = sum(len(idx) for _, idx in chosen.values())
    size = _point_size(n_drawn, window_size)
    legend = []
    offset = 1e-3 * scene.scale
    for name, (m, idx) in chosen.items():
        shown = f"{len(m):,}" if len(idx) == len(m) else f"{len(idx):,} of {len(m):,}"
        tint = caustic_tint if name == "caustic" else None
        legend.append([f"{name} photons ({shown})", tint if tint is not None else LEGEND_COLORS[name]])
        if not len(idx):
            continue
        # A photon lies exactly on its surface; move it back along its direction of travel
        # (to the lit side) so the surface does not cover half of it.
        pos = m.position[idx] - offset * m.direction[idx]
        cloud = pv.PolyData(np.ascontiguousarray(pos, dtype=float))
        cloud.point_data["power_rgb"] = photon_colors(m.power[idx], tint=tint)
        # Caustic photons are fewer and the point of the caustic map: slightly larger, and
        # drawn in their own hue, since they usually have the global photons' colour (glass
        # absorbs nothing). Lighting off: the colour shown is the power, not the power
        # shaded by VTK's lights.
        actors[f"{name} photons"] = plotter.add_points(
            cloud, scalars="power_rgb", rgb=True, render_points_as_spheres=True,
            point_size=size * (1.4 if name == "caustic" else 1.0), lighting=False,
            show_scalar_bar=False, name=f"{name}_photons")

    if paths:
        for name, k, actor in _add_paths(plotter, maps.paths):
            legend.append([f"{name} paths ({k} photons)", PATH_COLORS[name]])
            actors[f"{name} paths"] = actor
    _add_labels(plotter, f"{scene.name}: photons coloured by power", legend, window_size)
    if not off_screen:
        _add_toggles(plotter, actors, window_size)
    _set_camera(plotter, scene)
    return plotter


def _add_toggles(plotter, actors, window_size):
    """Check boxes, bottom left, that show and hide each photon map and path set.

    In a window the maps hide each other; switching one off is the quickest way to see the
    other (or the surfaces under both).
    """
    box = max(16, int(window_size[1]) // 32)
    for i, (label, actor) in enumerate(actors.items()):
        # Top down in the order of the labels at the top left.
        y = 10 + (len(actors) - 1 - i) * (box + 8)

        def toggle(on, actor=actor):
            actor.SetVisibility(bool(on))

        plotter.add_checkbox_button_widget(toggle, value=True, position=(10, y), size=box, border_size=2,
                                           color_on=(0.8, 0.8, 0.8), color_off=(0.25, 0.25, 0.25))
        plotter.add_text(label, position=(box + 18, y + box // 4), font_size=max(8, box // 3), color="white",
                         name=f"toggle{i}")


def _add_labels(plotter, title, entries, window_size):
    """The title and one line per legend entry, each in its entry's colour, top left.

    Plain text actors rather than pyvista's legend box: the box sizes its text from the
    window and overflows it in off-screen renders.
    """
    height = int(window_size[1])
    font = max(8, min(14, height // 55))
    step = int(2.0 * font)
    lines = [(title, (1.0, 1.0, 1.0), 10)] + [(label, color, 18) for label, color in entries]
    for i, (text, color, x) in enumerate(lines):
        actor = plotter.add_text(text, position=(x, height - step * (i + 1) - 4), font_size=font,
                                 color=tuple(float(c) for c in color), name=f"label{i}")
        # A dark box behind each line keeps it readable over bright photons.
        prop = actor.GetTextProperty()
        prop.SetBackgroundColor(0.0, 0.0, 0.0)
        prop.SetBackgroundOpacity(0.55)


def _add_paths(plotter, recorded):
    """Draw recorded path segments; return ``[(map name, photons drawn, actor)]``."""
    import pyvista as pv

    drawn = []
    for name in ("global", "caustic"):
        p = recorded.get(name) if recorded else None
        if p is None or not len(p["start"]):
            continue
        start = np.asarray(p["start"], dtype=float)
        end = np.asarray(p["end"], dtype=float)
        m = len(start)
        points = np.empty((2 * m, 3))
        points[0::2], points[1::2] = start, end
        lines = np.hstack([np.full((m, 1), 2), np.arange(2 * m).reshape(m, 2)]).ravel()
        actor = plotter.add_mesh(pv.PolyData(points, lines=lines), color=PATH_COLORS[name], line_width=2,
                                 lighting=False, name=f"{name}_paths")
        drawn.append((name, len(np.unique(p["photon"])), actor))
    if not drawn:
        warnings.warn("the photon-map file has no recorded paths; trace with "
                      "'photonlab trace SCENE --paths K' to record the paths of K photons per map",
                      UserWarning, stacklevel=3)
    return drawn


def _has_display():
    """Whether an interactive window can open (Linux needs an X11 or Wayland display)."""
    if sys.platform.startswith("linux") or "bsd" in sys.platform:
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


def display_problem():
    """Why no window can open here, or ``None`` when one can.

    A ``DISPLAY`` left over from an ssh session or a closed Xvfb looks set but leads nowhere;
    VTK would then print raw X errors and show nothing. The X server is asked for directly:
    its socket for a local display, its TCP port (0.5 s at most) for a remote one.
    """
    if not (sys.platform.startswith("linux") or "bsd" in sys.platform):
        return None
    wayland = os.environ.get("WAYLAND_DISPLAY")
    if wayland:
        runtime = os.environ.get("XDG_RUNTIME_DIR", "")
        if Path(wayland).is_absolute() and Path(wayland).exists() or (Path(runtime) / wayland).exists():
            return None
    display = os.environ.get("DISPLAY")
    if not display:
        return "no display to open the 3D view on (DISPLAY is not set)"
    import re
    import socket

    m = re.fullmatch(r"(?:(unix|[^:]*)/?)?(?:([^:]*)):(\d+)(?:\.\d+)?", display)
    if not m:
        return f"DISPLAY={display!r} is not a display name like ':0' or 'host:10.0'"
    host, number = m.group(2) or m.group(1) or "", int(m.group(3))
    try:
        if host in ("", "unix"):
            # Xorg listens on an abstract socket (Linux) and on a file; some sandboxes
            # expose only one of the two.
            for address in (f"\0/tmp/.X11-unix/X{number}", f"/tmp/.X11-unix/X{number}"):
                try:
                    with socket.socket(socket.AF_UNIX, socket.SOCK_STREAM) as sock:
                        sock.settimeout(0.5)
                        sock.connect(address)
                    break
                except OSError:
                    continue
            else:
                raise OSError("no X socket")
        else:
            socket.create_connection((host, 6000 + number), timeout=0.5).close()
    except OSError:
        return (f"DISPLAY={display} is set but no X server answers there (a display left over from "
                "an old session?)")
    return None


class _quiet_vtk_if_headless:
    """Silence VTK's "bad X server connection" warning when rendering off screen headless.

    On a machine without a display VTK first tries X11, warns, then falls back to EGL or
    OSMesa and renders fine; the warning would only confuse the user.
    """

    def __init__(self, off_screen):
        self.active = off_screen and display_problem() is not None

    def __enter__(self):
        if self.active:
            import pyvista as pv

            try:
                self.context = pv.vtk_verbosity("error")
                self.context.__enter__()
            except AttributeError:  # pyvista < 0.45
                self.active = False
        return self

    def __exit__(self, *exc):
        if self.active:
            self.context.__exit__(*exc)
        return False


def _import_pyvista():
    try:
        import pyvista as pv
    except ImportError as exc:
        raise PhotonlabError(f"the 3D view needs pyvista ({exc}); install it with 'pip install pyvista'") from None
    return pv


def _scene_for(npz_path, source):
    """Load the scene a photon-map file was traced in, from its recorded ``scene_source``."""
    from .scenes import load_scene

    if not source:
        raise PhotonlabError(f"{npz_path}: the file does not record which scene it was traced in; "
                             "pass the scene explicitly (show_photons(..., scene=...))")
    # A scene file path was recorded relative to where 'trace' ran; also try it next to the
    # .npz, so that a folder with both can be moved or viewed from elsewhere.
    beside = Path(npz_path).parent / source
    if not Path(source).is_absolute() and not Path(source).exists() and beside.exists():
        source_to_load = str(beside)
    else:
        source_to_load = source
    try:
        return load_scene(source_to_load)
    except PhotonlabError as exc:
        raise PhotonlabError(f"{npz_path}: cannot load the scene it was traced in ({source!r}): {exc}") from None


def show_photons(npz_path, screenshot=None, paths=False, max_photons=200_000, window_size=(1024, 768),
                 scene=None, notebook=None, jupyter_backend=None):
    """Show the photons of a photon-map file in their scene, in a window or as a PNG.

    Parameters
    ----------
    npz_path : str or Path
        A file written by ``photonlab trace --out`` (:func:`photonlab.io.save_photon_maps`).
    screenshot : str or Path, optional
        Render off screen and save the image to this PNG instead of opening a window.
    paths : bool
        Also draw the recorded photon paths (traced with ``--paths K``).
    max_photons : int
        Photons drawn per map at most (a fixed-seed subsample of larger maps).
    window_size : (int, int)
        Width and height of the window or image in pixels.
    scene : Scene or str, optional
        The scene to draw; by default the one recorded in the file.
    notebook : bool, optional
        Draw into the Jupyter notebook this runs in (default: when in one and no screenshot
        is asked for); returns pyvista's notebook view.
    jupyter_backend : str, optional
        pyvista's notebook backend (default: ``"trame"``, interactive, when installed, else
        ``"static"``).

    Raises
    ------
    PhotonlabError
        If the file cannot be read, its scene cannot be loaded, the screenshot cannot be
        written, or no screenshot is asked for and there is no display to open a window on.
    """
    from .io import load_photon_maps

    maps, source = load_photon_maps(npz_path)
    if scene is None:
        scene = _scene_for(npz_path, source)
    if notebook is None:
        notebook = screenshot is None and in_notebook()
    if screenshot is None and not notebook:
        problem = display_problem()
        if problem:
            raise PhotonlabError(f"{problem}; render to an image with --screenshot out.png, or write an "
                                 "interactive page with --html out.html")
    plotter = photon_plotter(scene, maps, paths=paths, max_photons=max_photons,
                             off_screen=screenshot is not None or notebook, window_size=window_size)
    if notebook:
        # pyvista's notebook backends: 'trame' is interactive (pip install "photonlab[notebook]"),
        # 'static' a picture that needs nothing more.
        backend = jupyter_backend or ("trame" if _has_trame() else "static")
        return plotter.show(jupyter_backend=backend)
    try:
        if screenshot is None:
            plotter.show(title=f"photonlab: {Path(npz_path).name}")
            return None
        from .io import atomic_write

        out = Path(screenshot)
        try:
            with atomic_write(out) as tmp:
                plotter.screenshot(str(tmp))
        except (OSError, ValueError) as exc:
            raise PhotonlabError(f"cannot write the screenshot {out}: {exc}") from None
    finally:
        if not notebook:
            plotter.close()
    return None


def in_notebook():
    """Whether this runs in a Jupyter kernel (where pyvista draws into the notebook)."""
    shell = sys.modules.get("IPython")
    try:
        ip = shell.get_ipython() if shell else None
    except Exception:  # noqa: BLE001 - any IPython oddity means "not a notebook"
        return False
    return ip is not None and type(ip).__name__ == "ZMQInteractiveShell"


def _has_trame():
    import importlib.util

    return all(importlib.util.find_spec(m) is not None for m in ("trame", "trame_vtk"))


def write_html(npz_path, out_path, paths=False, max_photons=100_000, scene=None):
    """Write an interactive page of the photons in their scene that works offline.

    The page is one file: the scene's triangles and the photons (a fixed subsample of at
    most ``max_photons`` per map) are embedded as base64 float32 arrays, and a small WebGL
    program draws them; drag to turn, wheel to zoom, check boxes toggle the maps. No
    network, no plug-in.

    Parameters
    ----------
    npz_path : str or Path
        A file written by ``photonlab trace --out``.
    out_path : str or Path
        The ``.html`` to write (atomically).
    paths : bool
        Also draw the recorded photon paths.
    max_photons : int
    scene : Scene or str, optional

    Returns
    -------
    Path
    """
    from .io import atomic_write, load_photon_maps
    from .viewer_html import page

    maps, source = load_photon_maps(npz_path)
    if scene is None:
        scene = _scene_for(npz_path, source)
    layers = []
    for name, m in (("global", maps.global_map), ("caustic", maps.caustic_map)):
        if not len(m):
            continue
        keep = _subsample(len(m), max_photons)
        tint = CAUSTIC_TINT if name == "caustic" else None
        layers.append({"name": f"{name} map", "count": len(m), "shown": len(keep),
                       "points": m.position[keep], "colors": photon_colors(m.power[keep], tint=tint),
                       "size": 3.0 if name == "caustic" else 2.0})
    segments = []
    if paths:
        for name in ("global", "caustic"):
            p = maps.paths.get(name)
            if p is not None and len(p["start"]):
                segments.append({"name": f"{name} paths", "start": p["start"], "end": p["end"],
                                 "color": PATH_COLORS[name]})
        if not segments:
            warnings.warn("the photon-map file has no recorded paths; trace with "
                          "'photonlab trace SCENE --paths K' to record the paths of K photons per map",
                          UserWarning, stacklevel=2)
    tris, colors, alpha, walls = [], [], [], []
    for kind, is_wall, t, c in _triangle_groups(scene):
        col = c if kind == "diffuse" else np.tile(MIRROR_COLOR if kind == "mirror" else GLASS_COLOR, (len(t), 1))
        tris.append(t)
        colors.append(col)
        alpha.append(np.full(len(t), GLASS_OPACITY if kind == "glass" else 1.0))
        walls.append(np.full(len(t), bool(is_wall)))
    from .scenes.model import SquareLight

    for light in scene.lights:
        if isinstance(light, SquareLight):
            # A hair in front of the surface it may be part of, as in the pyvista view.
            q = light.vertices + 2e-3 * scene.scale * light.normal
            tris.append(np.array([[q[0], q[1], q[2]], [q[0], q[2], q[3]]]))
            colors.append(np.tile(_emission_color(light.radiance), (2, 1)))
            alpha.append(np.ones(2))
            walls.append(np.zeros(2, dtype=bool))
    surfaces = {"wall": np.concatenate(walls) if walls else np.zeros(0, dtype=bool),"triangles": np.concatenate(tris) if tris else np.zeros((0, 3, 3)),
                "colors": np.concatenate(colors) if colors else np.zeros((0, 3)),
                "alpha": np.concatenate(alpha) if alpha else np.zeros(0)}
    mats = scene.materials
    spheres = []
    for c, r, m in zip(scene.sphere_center, scene.sphere_radius, scene.sphere_material):
        if mats.is_dielectric[m]:
            spheres.append((c, r, GLASS_COLOR, GLASS_OPACITY))
        elif mats.diffuse[m].max() > 0:
            spheres.append((c, r, mats.diffuse[m], 1.0))
        else:
            spheres.append((c, r, MIRROR_COLOR, 1.0))
    cam = scene.camera
    camera = None if cam is None else {"position": cam.position, "direction": cam.direction, "up": cam.up,
                                       "fov_deg": cam.fov_y_deg}
    doc = page(title=f"photonlab: {Path(npz_path).name} ({scene.name})", surfaces=surfaces, layers=layers,
               segments=segments, camera=camera, center=scene.bounding_sphere[0],
               radius=scene.bounding_sphere[1], background=BACKGROUND, spheres=spheres)
    out = Path(out_path)
    with atomic_write(out) as tmp:
        tmp.write_text(doc, encoding="utf-8")
    return out
