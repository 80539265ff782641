"""Photon maps on disk: the NPZ format of ``photonlab trace --out``.

For each map ``<map>`` in ``global``, ``caustic``:

==========================  ==============  ===============================================
key                         shape           meaning
==========================  ==============  ===============================================
``<map>_position``          (n, 3) float64  where the photon was stored
``<map>_direction``         (n, 3) float64  its direction of travel as it arrived (incoming)
``<map>_power``             (n, 3) float64  RGB flux, ``Φ_light / N_emitted`` × scattering
``<map>_emitted``           ()     int64    photons emitted to fill this map
``<map>_normal``            (n, 3) float64  surface normal on the side the photon arrived
``<map>_bounces``           (n,)   int32    bounces before it was stored (0: direct hit)
==========================  ==============  ===============================================

and ``scene`` (the scene's name), ``scene_source`` (the built-in name or file path it was
loaded from), ``units``. Optional ``paths_<map>_start``, ``paths_<map>_end`` (m, 3) and
``paths_<map>_photon`` (m,) hold recorded path segments for the 3D view.

Power is in the scene's units: the power of the photons landing on a small patch divided by
the patch's area estimates the irradiance there.
"""

from pathlib import Path

import numpy as np

from .errors import PhotonlabError
from .tracer import PhotonMaps, StoredPhotons

MAPS = ("global", "caustic")


def save_photon_maps(path, maps, scene_source="", units=""):
    """Write :class:`~photonlab.tracer.PhotonMaps` to ``path`` (.npz)."""
    data = {"scene": np.array(maps.scene_name), "scene_source": np.array(str(scene_source)),
            "units": np.array(units)}
    for name, m in zip(MAPS, (maps.global_map, maps.caustic_map)):
        data[f"{name}_position"] = m.position
        data[f"{name}_direction"] = m.direction
        data[f"{name}_power"] = m.power
        data[f"{name}_emitted"] = np.array(m.emitted, dtype=np.int64)
        data[f"{name}_normal"] = m.normal
        data[f"{name}_bounces"] = m.bounces
    for name, p in maps.paths.items():
        for key, value in p.items():
            data[f"paths_{name}_{key}"] = value
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **data)


def load_photon_maps(path):
    """Read an NPZ written by :func:`save_photon_maps`.

    Returns
    -------
    maps : PhotonMaps
    scene_source : str
    """
    try:
        f = np.load(path)
    except (OSError, ValueError) as exc:
        raise PhotonlabError(f"{path}: cannot read photon maps ({exc}); give an .npz written by "
                             "'photonlab trace --out'") from None
    with f:
        missing = [f"{m}_{k}" for m in MAPS for k in ("position", "direction", "power", "emitted")
                   if f"{m}_{k}" not in f]
        if missing:
            raise PhotonlabError(f"{path}: not a photonlab photon-map file (missing {', '.join(missing)})")
        stored = [StoredPhotons(f[f"{m}_position"], f[f"{m}_direction"], f[f"{m}_power"], int(f[f"{m}_emitted"]),
                                f[f"{m}_normal"] if f"{m}_normal" in f else None,
                                f[f"{m}_bounces"] if f"{m}_bounces" in f else None)
                  for m in MAPS]
        paths = {}
        for m in MAPS:
            if f"paths_{m}_start" in f:
                paths[m] = {k: f[f"paths_{m}_{k}"] for k in ("start", "end", "photon")}
        scene = str(f["scene"]) if "scene" in f else ""
        source = str(f["scene_source"]) if "scene_source" in f else scene
    return PhotonMaps(stored[0], stored[1], scene, 0, paths), source
