"""Scenes as data.

A scene is a JSON file (format: ``docs/scene-format.md``) read into a :class:`Scene`, a
structure of arrays: triangles, spheres, a material table, lights and a pinhole camera.
Built-in scenes are looked up by name (``cornell``, ``box``); any other argument is a path.
"""

from .model import (
    Camera,
    Materials,
    PointLight,
    Scene,
    SkyLight,
    SpotLight,
    SquareLight,
    SunLight,
)
from .library import builtin_scenes, load_scene
from .loader import parse_scene

__all__ = [
    "Camera",
    "Materials",
    "PointLight",
    "Scene",
    "SkyLight",
    "SpotLight",
    "SquareLight",
    "SunLight",
    "builtin_scenes",
    "load_scene",
    "parse_scene",
]
