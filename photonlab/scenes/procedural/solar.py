"""Where the sun is, and what colour it is: the daylight of the procedural scenes.

Solar position
--------------
The NOAA "General Solar Position Calculations" with Spencer's (1971) Fourier series. For
day of the year ``d`` and UTC hour ``h`` the fractional year is

    γ = 2π/365 · (d − 1 + (h − 12)/24)                                          (radians)

and from it the *equation of time* (minutes by which the sundial runs ahead of the clock)

    EoT = 229.18 (0.000075 + 0.001868 cos γ − 0.032077 sin γ − 0.014615 cos 2γ − 0.040849 sin 2γ)

and the sun's *declination*

    δ = 0.006918 − 0.399912 cos γ + 0.070257 sin γ − 0.006758 cos 2γ + 0.000907 sin 2γ
        − 0.002697 cos 3γ + 0.00148 sin 3γ.                                      (radians)

True solar time (minutes) is the local clock time plus ``EoT + 4·longitude − 60·utc_offset``
(longitude in degrees east); the *hour angle* is ``H = tst/4 − 180°``. Then

    sin(elevation) = sin φ sin δ + cos φ cos δ cos H
    azimuth        = atan2(−sin H cos δ, sin δ cos φ − cos δ sin φ cos H)   (from north, clockwise)

for latitude φ. Sunrise and sunset are where the sun's centre is 0.833° below the horizon
(refraction and the sun's radius): ``cos H₀ = cos 90.833° / (cos φ cos δ) − tan φ tan δ``.
The elevation returned is geometric (no refraction), good to a few hundredths of a degree
away from the horizon.

Sun colour
----------
Sunlight crossing the atmosphere along a path of *air mass* ``m`` (1 with the sun overhead,
about 38 at the horizon; Kasten and Young 1989)

    m = 1 / (cos z + 0.50572 (96.07995° − z)^−1.6364)                    (zenith angle z in degrees)

keeps the fraction ``T_c = exp(−m τ_c)`` per colour channel, with the optical depth of
Rayleigh scattering by air, ``τ_R = 0.008735 λ^−4.08`` (λ in µm; Leckner 1978), plus
aerosol haze, ``τ_a = β λ^−1.3`` (Ångström's formula with turbidity β). Blue
(λ = 0.465 µm) is scattered about three times more than red (0.61 µm), so a low sun, seen
through a long air mass, is dimmer and redder.

The scene's :class:`~photonlab.scenes.SunLight` irradiance is the direct *normal*
irradiance ``E₀ T_c``; the renderer applies the cosine of the surface, so a horizontal
ground receives ``E₀ T_c sin(elevation)`` and darkens twice over as the sun sinks.

The scenes' sun and sky come from Preetham's model (:mod:`.sky`), whose sun
transmittance is this formula with ozone added and ``β`` set by the turbidity;
:func:`sun_irradiance` and :func:`sky_radiance` below are the simpler estimates kept for
comparison (:func:`sky_radiance` is a uniform dome: the light scattered out of the direct
beam, half of the Rayleigh part and 40 % of the aerosol part going down, ``L = E_sky / π``).
"""

from __future__ import annotations

import datetime as _dt
import math
from dataclasses import dataclass

import numpy as np

from ...errors import SceneError

#: Wavelengths (µm) that stand for the red, green and blue channels.
WAVELENGTHS_UM = np.array([0.610, 0.550, 0.465])
#: Extraterrestrial direct normal irradiance per channel (W/m², the solar constant split in three).
SOLAR_CONSTANT_RGB = np.full(3, 1361.0 / 3)


@dataclass(frozen=True)
class SolarPosition:
    """The sun seen from one place at one moment (angles in degrees, times in minutes/hours)."""

    elevation_deg: float
    azimuth_deg: float
    declination_deg: float
    hour_angle_deg: float
    equation_of_time_min: float
    solar_time_h: float

    @property
    def zenith_deg(self):
        return 90.0 - self.elevation_deg


def _day_of_year(day):
    return day.timetuple().tm_yday, 366 if _is_leap(day.year) else 365


def _is_leap(year):
    return year % 4 == 0 and (year % 100 != 0 or year % 400 == 0)


def _spencer(day, utc_hour):
    doy, days = _day_of_year(day)
    g = 2 * math.pi / days * (doy - 1 + (utc_hour - 12) / 24)
    eot = 229.18 * (0.000075 + 0.001868 * math.cos(g) - 0.032077 * math.sin(g)
                    - 0.014615 * math.cos(2 * g) - 0.040849 * math.sin(2 * g))
    decl = (0.006918 - 0.399912 * math.cos(g) + 0.070257 * math.sin(g) - 0.006758 * math.cos(2 * g)
            + 0.000907 * math.sin(2 * g) - 0.002697 * math.cos(3 * g) + 0.00148 * math.sin(3 * g))
    return eot, decl


def _as_date(day):
    if isinstance(day, _dt.datetime):
        return day.date()
    if isinstance(day, _dt.date):
        return day
    try:
        return _dt.date.fromisoformat(str(day))
    except ValueError:
        raise SceneError(f"not a date \"YYYY-MM-DD\": {day!r}") from None


def solar_position(day, local_time_h, latitude, longitude, utc_offset):
    """The sun's elevation and azimuth.

    Parameters
    ----------
    day : datetime.date or "YYYY-MM-DD"
    local_time_h : float
        Local clock time in hours (15.5 is 15:30).
    latitude : float
        Degrees north (negative south).
    longitude : float
        Degrees east (negative west).
    utc_offset : float
        Hours the local clock is ahead of UTC (−5 for US Central Daylight Time, +2 for
        Central European Summer Time).

    Returns
    -------
    SolarPosition
    """
    day = _as_date(day)
    eot, decl = _spencer(day, local_time_h - utc_offset)
    tst = local_time_h * 60 + eot + 4 * longitude - 60 * utc_offset
    ha = math.radians(tst / 4 - 180)
    phi = math.radians(latitude)
    sin_el = math.sin(phi) * math.sin(decl) + math.cos(phi) * math.cos(decl) * math.cos(ha)
    el = math.asin(max(-1.0, min(1.0, sin_el)))
    az = math.atan2(-math.sin(ha) * math.cos(decl),
                    math.sin(decl) * math.cos(phi) - math.cos(decl) * math.sin(phi) * math.cos(ha))
    return SolarPosition(math.degrees(el), math.degrees(az) % 360, math.degrees(decl), math.degrees(ha),
                         eot, tst / 60)


def sunrise_sunset(day, latitude, longitude, utc_offset):
    """Local clock times (hours) of sunrise, solar noon and sunset.

    Returns
    -------
    (sunrise, noon, sunset) : floats, or ``(nan, noon, nan)`` in polar day or night.
    """
    day = _as_date(day)
    noon = 12.0
    for _ in range(3):  # the equation of time and declination at (about) noon
        eot, decl = _spencer(day, noon - utc_offset)
        noon = (720 - 4 * longitude - eot) / 60 + utc_offset
    phi = math.radians(latitude)
    cos_h0 = math.cos(math.radians(90.833)) / (math.cos(phi) * math.cos(decl)) - math.tan(phi) * math.tan(decl)
    if abs(cos_h0) > 1:
        return math.nan, noon, math.nan
    h0 = math.degrees(math.acos(cos_h0))
    return noon - h0 / 15, noon, noon + h0 / 15


def air_mass(elevation_deg):
    """Relative optical air mass of Kasten and Young (1989); ``inf`` below the horizon."""
    z = 90.0 - float(elevation_deg)
    if z >= 96.07995:
        return math.inf
    return 1.0 / (math.cos(math.radians(z)) + 0.50572 * (96.07995 - z) ** -1.6364)


def optical_depth(aerosol=0.05):
    """Per-channel optical depth at air mass 1: Rayleigh ``0.008735 λ^−4.08`` plus aerosol ``β λ^−1.3``."""
    rayleigh = 0.008735 * WAVELENGTHS_UM ** -4.08
    return rayleigh, aerosol * WAVELENGTHS_UM ** -1.3


def sun_irradiance(elevation_deg, aerosol=0.05, solar_constant=SOLAR_CONSTANT_RGB):
    """Direct normal irradiance of the sun (RGB, W/m² per channel) after the atmosphere.

    Zero with the sun below the horizon.
    """
    if elevation_deg <= 0:
        return np.zeros(3)
    m = air_mass(elevation_deg)
    tau_r, tau_a = optical_depth(aerosol)
    return np.asarray(solar_constant, dtype=float) * np.exp(-m * (tau_r + tau_a))


def sky_radiance(elevation_deg, aerosol=0.05, solar_constant=SOLAR_CONSTANT_RGB):
    """Radiance of a uniform sky dome (RGB): the rough single-scattering estimate of the module doc.

    A faint twilight floor keeps it positive for a sun just under the horizon.
    """
    e0 = np.asarray(solar_constant, dtype=float)
    el = max(float(elevation_deg), 0.0)
    m = air_mass(max(el, 0.5))
    tau_r, tau_a = optical_depth(aerosol)
    scattered = 0.5 * (1 - np.exp(-m * tau_r)) + 0.4 * (1 - np.exp(-m * tau_a))
    down = e0 * math.sin(math.radians(max(el, 0.5))) * scattered * np.exp(-0.25 * m * (tau_r + tau_a))
    return down / math.pi


def sun_direction(elevation_deg, azimuth_deg, z_azimuth=180.0):
    """Direction of travel of sunlight (unit, pointing down) in scene axes.

    Scene axes: +y up and, by default, +x east, −z north (so +z south). The azimuth is
    measured from north towards east. ``z_azimuth`` is the compass azimuth of the scene's
    +z axis: 180 for those axes; a building turned θ west of south has ``180 + θ``, and
    the sun turns by −θ about +y in its axes.
    """
    el, az = math.radians(elevation_deg), math.radians(azimuth_deg - z_azimuth + 180.0)
    to_sun = np.array([math.cos(el) * math.sin(az), math.sin(el), -math.cos(el) * math.cos(az)])
    return -to_sun


@dataclass(frozen=True)
class Daylight:
    """The sun and sky of one moment, ready for a scene file.

    ``sky`` is the :class:`~.sky.PreethamSky` of the moment; ``sky_radiance`` its uniform
    equivalent (the constant radiance with the same horizontal irradiance).
    """

    position: SolarPosition
    direction: np.ndarray
    irradiance: np.ndarray
    sky_radiance: np.ndarray
    air_mass: float
    sky: object = None
    turbidity: float = None

    def lights(self, sky=True):
        """The JSON light objects: the sun, and the sky (Preetham's model) if ``sky``."""
        from .sky import sky_spec

        out = [{"type": "sun", "name": "sun", "direction": [float(x) for x in self.direction],
                "irradiance": [float(x) for x in self.irradiance]}]
        if sky:
            out.append(sky_spec(self.sky))
        return out


def daylight(day, local_time_h, latitude, longitude, utc_offset, turbidity=2.2, scene="scene", z_azimuth=180.0):
    """Sun direction, sun irradiance and sky of Preetham's model at a place and moment.

    One turbidity sets both: the sun's colour is the transmittance of the model's
    atmosphere along the air mass (:func:`.sky.sun_transmittance`), the sky is its Perez
    distribution (:class:`.sky.PreethamSky`). ``z_azimuth`` is the compass direction of the
    scene's +z axis (:func:`sun_direction`); the sky turns with the sun.

    Raises
    ------
    SceneError
        If the sun is below the horizon then (the message gives sunrise and sunset).
    """
    from .sky import PreethamSky, sun_transmittance

    pos = solar_position(day, local_time_h, latitude, longitude, utc_offset)
    if pos.elevation_deg <= 0.5:
        rise, _, set_ = sunrise_sunset(day, latitude, longitude, utc_offset)
        when = (f"sunrise is at {_clock(rise)} and sunset at {_clock(set_)}" if math.isfinite(rise)
                else "it is polar night")
        raise SceneError(
            f"scene {scene!r}: the sun is {'below' if pos.elevation_deg <= 0 else 'on'} the horizon at "
            f"{_clock(local_time_h)} on {_as_date(day).isoformat()} (elevation {pos.elevation_deg:.1f}°); "
            f"{when} there; choose a time in between")
    direction = sun_direction(pos.elevation_deg, pos.azimuth_deg, z_azimuth)
    m = air_mass(pos.elevation_deg)
    sun = SOLAR_CONSTANT_RGB * sun_transmittance(m, turbidity, WAVELENGTHS_UM)
    sky = PreethamSky(-direction, turbidity)
    return Daylight(pos, direction, sun, sky.uniform_equivalent(), m, sky, turbidity)


def _clock(hours):
    minutes = int(round(hours * 60)) % (24 * 60)
    return f"{minutes // 60:02d}:{minutes % 60:02d}"
