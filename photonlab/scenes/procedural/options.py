"""Checking the options of procedural scenes: every bad value is one clear SceneError."""

from __future__ import annotations

import datetime as _dt
import math
import re

from ...errors import SceneError


def check_options(scene, given, defaults):
    """``defaults`` updated with ``given``; an unknown option name is a SceneError."""
    unknown = sorted(set(given) - set(defaults))
    if unknown:
        raise SceneError(
            f"scene {scene!r} has no option {unknown[0]!r}; its options are "
            + ", ".join(f"{k}={defaults[k]!r}" for k in defaults)
        )
    out = dict(defaults)
    out.update(given)
    return out


def number(scene, name, value, low=-math.inf, high=math.inf):
    """A finite float in [low, high]."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise SceneError(f"scene {scene!r}: option {name} must be a finite number, got {value!r}")
    if not low <= value <= high:
        raise SceneError(f"scene {scene!r}: option {name} must be in [{low}, {high}], got {value!r}")
    return float(value)


def integer(scene, name, value, low=0, high=None):
    """A whole number in [low, high]."""
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int):
        raise SceneError(f"scene {scene!r}: option {name} must be a whole number, got {value!r}")
    if value < low or (high is not None and value > high):
        top = "" if high is None else f", at most {high}"
        raise SceneError(f"scene {scene!r}: option {name} must be at least {low}{top}, got {value}")
    return int(value)


def boolean(scene, name, value):
    if not isinstance(value, bool):
        raise SceneError(f"scene {scene!r}: option {name} must be true or false, got {value!r}")
    return value


_TIME = re.compile(r"^\s*(\d{1,2}):(\d{2})(?::(\d{2}(?:\.\d*)?))?\s*$")


def time_of_day(scene, name, value):
    """Local clock time ``"HH:MM"`` (or ``"HH:MM:SS"``, or hours as a number) → hours in [0, 24]."""
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        hours = number(scene, name, value, 0, 24)
        return hours
    m = _TIME.match(value) if isinstance(value, str) else None
    if m is None:
        raise SceneError(f"scene {scene!r}: option {name} must be a local time \"HH:MM\" such as "
                         f"\"15:00\", got {value!r}")
    h, mi, s = int(m.group(1)), int(m.group(2)), float(m.group(3) or 0)
    if h > 24 or mi > 59 or s >= 60 or (h == 24 and (mi or s)):
        raise SceneError(f"scene {scene!r}: option {name}: {value!r} is not a time of day; hours run "
                         "from 00 to 23 and minutes from 00 to 59 (\"15:00\", \"18:30\")")
    return h + mi / 60 + s / 3600


def date(scene, name, value):
    """A calendar date ``"YYYY-MM-DD"`` (or a ``datetime.date``) → ``datetime.date``."""
    if isinstance(value, _dt.datetime):
        return value.date()
    if isinstance(value, _dt.date):
        return value
    try:
        return _dt.date.fromisoformat(value)
    except (TypeError, ValueError):
        raise SceneError(f"scene {scene!r}: option {name} must be a date \"YYYY-MM-DD\" such as "
                         f"\"2026-06-21\", got {value!r}") from None


def daylight_options(scene, given):
    """The checked sun-and-sky options of a daylight scene (:mod:`.solar`, :mod:`.sky`).

    The moment (``time``, ``date``), the place (``latitude``, ``longitude``, ``utc_offset``
    in hours), the air's ``turbidity`` and whether to add the ``sky`` dome, taken from
    ``given`` (the scene's options with its defaults filled in, :func:`check_options`).
    """
    return {
        "time": time_of_day(scene, "time", given["time"]),
        "date": date(scene, "date", given["date"]),
        "latitude": number(scene, "latitude", given["latitude"], -90.0, 90.0),
        "longitude": number(scene, "longitude", given["longitude"], -180.0, 180.0),
        "utc_offset": number(scene, "utc_offset", given["utc_offset"], -14.0, 14.0),
        "turbidity": number(scene, "turbidity", given["turbidity"], 1.7, 10.0),
        "sky": boolean(scene, "sky", given["sky"]),
    }
