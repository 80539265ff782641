"""Scenes made by code rather than read from a file (the lecture's procedural scenes).

``GENERATED`` maps a scene name to a function ``(**options) -> Scene``.
"""

GENERATED = {}
