"""The Preetham, Shirley and Smits (1999) daylight model: sky radiance and the sun's colour.

Sky
---
The sky's luminance ``Y`` and chromaticity ``x, y`` in a direction at zenith angle ``θ``
and angle ``γ`` from the sun are Perez's formula

    F(θ, γ) = (1 + A e^(B / cos θ)) · (1 + C e^(D γ) + E cos² γ)

scaled so that the zenith has its measured value:

    Y(θ, γ) = Y_z · F(θ, γ) / F(0, θ_s)        (the same for x and y, each with its own A..E)

The five coefficients of each quantity are linear in the *turbidity* ``T`` (2: very clear,
3: clear, 6: hazy; :data:`PEREZ`). The zenith luminance (kcd/m²) is

    Y_z = (4.0453 T − 4.9710) tan χ − 0.2155 T + 2.4192,    χ = (4/9 − T/120)(π − 2 θ_s)

and the zenith chromaticities are cubic in the sun's zenith angle ``θ_s`` and quadratic in
``T`` (:data:`ZENITH_X`, :data:`ZENITH_Y`). ``x, y, Y`` become CIE XYZ and then linear
sRGB (D65).

Sun
---
The sun's colour comes from the same atmosphere: its direct beam keeps, per wavelength,
``τ_R τ_a τ_o`` of the extraterrestrial light along the air mass ``m`` (Preetham's
appendix): Rayleigh scattering ``τ_R = exp(−0.008735 λ^−4.08 m)`` (λ in µm), aerosols
``τ_a = exp(−β λ^−1.3 m)`` with Ångström's ``β = 0.04608 T − 0.04586`` from the same
turbidity, and ozone ``τ_o = exp(−k_o(λ) l m)`` (l = 0.35 cm). Blue is scattered out of
the beam most, so a low sun is dimmer and redder, and its scattered light is what makes
the sky blue: one turbidity sets both.

Units
-----
The sun's irradiance is in the scene's units, W/m² per RGB channel with the solar constant
split in three (:data:`.solar.SOLAR_CONSTANT_RGB`), so that RGB (1, 1, 1) has luminance 1.
The sky's luminance (cd/m²) is put in the same units by the luminous efficacy of that
extraterrestrial sun: its 1361 W/m² make 133.8 klux (Darula et al. 2005), so 1 cd/m² is
``453.7 / 133 800`` radiance units. Sun and sky are then in the right proportion.

A sky for the renderer
----------------------
:class:`PreethamSky` is a function of direction; :func:`uniform_equivalent` is the constant
radiance that gives a horizontal surface the same irradiance (``E_h / π``). The scene's
``sky`` light carries both (``docs/scene-format.md``): the renderer looks the sky up by
direction wherever a ray leaves the scene (seen directly, in mirrors and glass, in the
sky's irradiance at a point), and photons are emitted with the uniform equivalent, so the
sky puts the right flux into the photon maps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Perez coefficients (A, B, C, D, E) = slope · T + offset, for Y, x and y (Preetham 1999, appendix).
PEREZ = {
    "Y": (np.array([0.1787, -0.3554, -0.0227, 0.1206, -0.0670]), np.array([-1.4630, 0.4275, 5.3251, -2.5771, 0.3703])),
    "x": (np.array([-0.0193, -0.0665, -0.0004, -0.0641, -0.0033]), np.array([-0.2592, 0.0008, 0.2125, -0.8989, 0.0452])),
    "y": (np.array([-0.0167, -0.0950, -0.0079, -0.0441, -0.0109]), np.array([-0.2608, 0.0092, 0.2102, -1.6537, 0.0529])),
}
#: Zenith chromaticity: ``[T², T, 1] · M · [θ_s³, θ_s², θ_s, 1]``.
ZENITH_X = np.array([[0.00166, -0.00375, 0.00209, 0.0],
                     [-0.02903, 0.06377, -0.03202, 0.00394],
                     [0.11693, -0.21196, 0.06052, 0.25886]])
ZENITH_Y = np.array([[0.00275, -0.00610, 0.00317, 0.0],
                     [-0.04214, 0.08970, -0.04153, 0.00516],
                     [0.15346, -0.26756, 0.06670, 0.26688]])
#: CIE XYZ -> linear sRGB (D65).
XYZ_TO_RGB = np.array([[3.2406, -1.5372, -0.4986],
                       [-0.9689, 1.8758, 0.0415],
                       [0.0557, -0.2040, 1.0570]])
#: Ozone absorption coefficients k_o (1/cm) at the channel wavelengths 610, 550, 465 nm
#: (Preetham's table, Chappuis band).
OZONE_K = np.array([0.1125, 0.094, 0.0095])
OZONE_CM = 0.35
#: Radiance units per cd/m²: the extraterrestrial sun's luminance-weighted 1361/3 W/m² per
#: channel make 133.8 klux.
UNITS_PER_CD = (1361.0 / 3) / 133_800.0


def angstrom_beta(turbidity):
    """Ångström's aerosol coefficient β from Linke-like turbidity T (Preetham's fit)."""
    return 0.04608365822050 * turbidity - 0.04586025928522


def perez(theta, gamma, coeffs):
    """Perez's luminance distribution ``F(θ, γ)`` (arrays broadcast; angles in radians)."""
    a, b, c, d, e = coeffs
    cos_t = np.maximum(np.cos(theta), 1e-3)  # at the horizon e^(B/cos θ) -> 0 (B < 0)
    return (1 + a * np.exp(b / cos_t)) * (1 + c * np.exp(d * gamma) + e * np.cos(gamma) ** 2)


def zenith(theta_s, turbidity):
    """Zenith luminance (cd/m²) and chromaticity ``(Y_z, x_z, y_z)`` for a sun at zenith angle θ_s."""
    t = turbidity
    chi = (4.0 / 9.0 - t / 120.0) * (math.pi - 2 * theta_s)
    y_lum = ((4.0453 * t - 4.9710) * math.tan(chi) - 0.2155 * t + 2.4192) * 1000.0
    tv = np.array([t * t, t, 1.0])
    sv = np.array([theta_s ** 3, theta_s ** 2, theta_s, 1.0])
    return max(y_lum, 0.0), float(tv @ ZENITH_X @ sv), float(tv @ ZENITH_Y @ sv)


def xyY_to_rgb(x, y, lum):
    """Linear sRGB of chromaticity ``x, y`` and luminance ``lum`` (arrays of shape (N,))."""
    y = np.maximum(y, 1e-6)
    xyz = np.stack([x / y * lum, lum, (1 - x - y) / y * lum], axis=-1)
    return np.maximum(xyz @ XYZ_TO_RGB.T, 0.0)


@dataclass(frozen=True, eq=False)
class PreethamSky:
    """The clear sky of one sun position and turbidity, as a function of direction.

    Attributes
    ----------
    to_sun : ndarray of shape (3,)
        Unit vector towards the sun (above the horizon).
    turbidity : float
        2 (very clear) to about 10 (hazy).
    up : ndarray of shape (3,)
        The zenith.
    """

    to_sun: np.ndarray
    turbidity: float = 3.0
    up: np.ndarray = None

    def __post_init__(self):
        up = np.array([0.0, 1.0, 0.0]) if self.up is None else np.asarray(self.up, dtype=float)
        object.__setattr__(self, "up", up / np.linalg.norm(up))
        s = np.asarray(self.to_sun, dtype=float)
        object.__setattr__(self, "to_sun", s / np.linalg.norm(s))

    def __eq__(self, other):
        return (isinstance(other, PreethamSky) and self.turbidity == other.turbidity
                and np.array_equal(self.to_sun, other.to_sun) and np.array_equal(self.up, other.up))

    __hash__ = None

    @property
    def theta_s(self):
        """The sun's zenith angle (radians)."""
        return float(np.arccos(np.clip(self.to_sun @ self.up, -1.0, 1.0)))

    def radiance(self, view):
        """Sky radiance (RGB, scene units) seen looking along ``view`` (N, 3), towards the sky.

        Directions below the horizon see the radiance just above it: the model ends at the
        horizon, the scene's ground hides what is beyond.
        """
        view = np.asarray(view, dtype=float).reshape(-1, 3)
        v = view / np.linalg.norm(view, axis=1, keepdims=True)
        cos_t = np.clip(v @ self.up, 0.0, 1.0)
        theta = np.arccos(cos_t)
        gamma = np.arccos(np.clip(v @ self.to_sun, -1.0, 1.0))
        t, ts = self.turbidity, self.theta_s
        y_z, x_z, yc_z = zenith(ts, t)
        values = []
        for key, z in (("Y", y_z), ("x", x_z), ("y", yc_z)):
            slope, offset = PEREZ[key]
            coeffs = slope * t + offset
            values.append(z * perez(theta, gamma, coeffs) / perez(0.0, ts, coeffs))
        lum, x, y = values
        return xyY_to_rgb(x, y, lum * UNITS_PER_CD)

    __call__ = radiance

    def horizontal_irradiance(self, n=64):
        """Irradiance ``∫ L cos θ dω`` of the whole sky on an unshadowed horizontal surface
        (midpoint rule on an ``n × 4n`` grid of the hemisphere)."""
        th = (np.arange(n) + 0.5) / n * (math.pi / 2)
        ph = (np.arange(4 * n) + 0.5) / (4 * n) * (2 * math.pi)
        tt, pp = np.meshgrid(th, ph, indexing="ij")
        e1 = np.cross(self.up, [1.0, 0.0, 0.0] if abs(self.up[0]) < 0.9 else [0.0, 0.0, 1.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(self.up, e1)
        d = (np.sin(tt)[..., None] * (np.cos(pp)[..., None] * e1 + np.sin(pp)[..., None] * e2)
             + np.cos(tt)[..., None] * self.up)
        lum = self.radiance(d.reshape(-1, 3)).reshape(n, 4 * n, 3)
        w = (np.cos(tt) * np.sin(tt))[..., None] * (math.pi / 2 / n) * (2 * math.pi / (4 * n))
        return (lum * w).sum(axis=(0, 1))

    def uniform_equivalent(self):
        """The constant radiance with the same horizontal irradiance, ``E_h / π`` (RGB)."""
        return self.horizontal_irradiance() / math.pi


def sun_transmittance(air_mass, turbidity, wavelengths_um):
    """The fraction of the sun's direct beam that crosses the atmosphere, per wavelength."""
    lam = np.asarray(wavelengths_um, dtype=float)
    tau = 0.008735 * lam ** -4.08 + angstrom_beta(turbidity) * lam ** -1.3 + OZONE_K * OZONE_CM
    return np.exp(-air_mass * tau)


def sky_spec(sky, name="sky"):
    """The scene file's ``sky`` light of a :class:`PreethamSky` (``docs/scene-format.md``)."""
    return {"type": "sky", "name": name, "radiance": [float(c) for c in sky.uniform_equivalent()],
            "up": [float(c) for c in sky.up],
            "model": {"name": "preetham", "turbidity": float(sky.turbidity),
                      "sun": [float(c) for c in sky.to_sun]}}


def sky_from_spec(model, up, where="sky"):
    """A :class:`PreethamSky` from a scene file's ``model`` object.

    Raises
    ------
    ValueError
        Naming what is wrong, for the loader to report.
    """
    if not isinstance(model, dict):
        raise ValueError(f"{where}.model must be an object like {{\"name\": \"preetham\", \"turbidity\": 3, "
                         f"\"sun\": [x, y, z]}}")
    unknown = set(model) - {"name", "turbidity", "sun"}
    if unknown:
        raise ValueError(f"{where}.model: unknown key(s) {', '.join(sorted(map(repr, unknown)))}; "
                         f"use name, turbidity, sun")
    if model.get("name", "preetham") != "preetham":
        raise ValueError(f"{where}.model.name: unknown sky model {model.get('name')!r}; use \"preetham\"")
    t = model.get("turbidity", 3.0)
    if isinstance(t, bool) or not isinstance(t, (int, float)) or not 1.7 <= t <= 10.0:
        raise ValueError(f"{where}.model.turbidity must be a number from 1.7 to 10 (2 very clear, 6 hazy), "
                         f"not {t!r}")
    sun = model.get("sun")
    try:
        sun = np.asarray(sun, dtype=float)
        ok = sun.shape == (3,) and np.all(np.isfinite(sun)) and np.linalg.norm(sun) > 0
    except (TypeError, ValueError):
        ok = False
    if not ok:
        raise ValueError(f"{where}.model.sun must be the direction towards the sun, [x, y, z], not {model.get('sun')!r}")
    up = np.asarray(up, dtype=float)
    if sun @ up <= 0:
        raise ValueError(f"{where}.model.sun points below the horizon; the model is a daytime sky")
    return PreethamSky(sun, float(t), up)
