"""Compact photons: the 24-byte record a photon map keeps for every photon (Jensen 2001, ch. 5).

Jensen's photon is 20 bytes: its position as three 32-bit floats (12 bytes), its power as
four bytes of shared-exponent RGB (Ward's RGBE), its direction as two bytes (the angles θ and
φ quantised to 256 steps each) and a 2-byte flag (his kd-tree's split plane, since his photon
array *is* the tree). The renderer reads photons millions of times, scattered all over
memory: every byte less per photon is bandwidth and cache saved, and a map of a million
photons stays at 20 MB instead of 100.

``PHOTON_DTYPE`` is that record with two changes. Our maps keep their kd-tree beside the
photons, so the flag's two bytes hold the object the photon was stored on (``surface``:
estimates never take another object's photons). And we keep two bytes more: the surface
normal at the photon, quantised like its direction (the estimate leaves out photons of a
wall beside the point, whose normals differ), and how many bounces the photon made (zero:
a direct hit, which the precomputed irradiance leaves to the shadow rays).

============  =====  ==========================  =============================================
field         bytes  stored as                   decoded as
============  =====  ==========================  =============================================
position      12     3 × float32                 float64, the float32 value exactly
power         4      R, G, B mantissas, exponent ``m_c · 2^(E − 136)``   (:func:`decode_rgbe`)
direction     2      θ byte, φ byte              the bin's centre (:func:`decode_direction`)
normal        2      θ byte, φ byte              the bin's centre
surface       2      int16                       int64 (``-1``: unknown)
bounces       2      uint16, at most 65 535      int64
============  =====  ==========================  =============================================

Every encoder here is a pure function of an array; every decoder is exact and cheap (a
multiply by a power of two, a lookup in a table), so the map can keep only the packed
records and decode the rows a query reads. docs/photon-maps.md derives the error bounds.
"""

import functools

import numpy as np

__all__ = ["PHOTON_DTYPE", "FORMAT_VERSION", "MAX_BOUNCES", "encode_rgbe", "decode_rgbe", "encode_direction",
           "decode_direction", "direction_table", "position_dither", "pack_photons", "DECODERS",
           "RGBE_REL_ERROR", "RGBE_DITHER_ERROR", "DIRECTION_ERROR"]

#: The record of one stored photon: 24 bytes, no padding (see the module's table).
PHOTON_DTYPE = np.dtype([("position", "<f4", (3,)), ("power", "u1", (4,)), ("direction", "u1", (2,)),
                         ("normal", "u1", (2,)), ("surface", "<i2"), ("bounces", "<u2")])

#: The version of the photon-map file that stores these records (docs/photon-maps.md).
FORMAT_VERSION = 2

#: Bounces beyond this are stored as this (only ``bounces > 0`` is ever asked).
MAX_BOUNCES = np.iinfo(np.uint16).max

#: Largest error of an RGBE channel rounded to nearest, as a fraction of the photon's
#: largest channel: half a step of the 8-bit mantissa, 2^(e − 9), against a largest channel
#: of at least 127.75 · 2^(e − 8) (see :func:`encode_rgbe`).
RGBE_REL_ERROR = 1.0 / 255.5

#: The same bound for dithered rounding (what the photon maps store): under a whole step,
#: 2^(e − 8), against a largest channel of at least 127.5 · 2^(e − 8).
RGBE_DITHER_ERROR = 1.0 / 127.5

#: Largest angle (radians) between a unit direction and its decoded bin centre: half a θ bin
#: along the meridian plus at most half a φ bin along the circle of latitude,
#: π/512 + π/256 (see :func:`encode_direction`).
DIRECTION_ERROR = 3 * np.pi / 512

# The exponent byte is e + 128 (Ward's bias); byte 0 means "zero power". e ranges over
# -127 ... 127, so powers from 2^-128 (2.9e-39) to just below 2^127 (1.7e38) are stored.
_E_BIAS = 128
_E_MIN, _E_MAX = -127, 127


def encode_rgbe(power, dither=None):
    """Pack RGB powers into Ward's shared-exponent RGBE bytes, rounding to nearest or dithered.

    The largest channel sets a common exponent ``e = ceil(log2 max)`` (the smallest integer
    with ``max_c < 2^e``; one more where the top mantissa would round up to 256). Each
    channel keeps an 8-bit mantissa and the exponent is stored biased by 128:

        m_c = floor(c / 2^e · 256 + u),     E = e + 128,

    with ``u = 1/2`` (round to nearest) or the photon's ``dither`` ``u`` in [0, 1).

    *Round to nearest* leaves every channel within half a step:
    ``|ĉ − c| ≤ 2^(e − 9) ≤ max_c / 255.5`` (:data:`RGBE_REL_ERROR`; Ward's ``floor``, u = 0,
    errs a whole step and always low). But it errs the same way for equal powers, and most
    of a global map's photons share a few powers (every direct hit of a light carries
    ``Φ / N``): the Box's global map then holds 0.1-0.2 % more or less power per channel than
    it should, more than its noise from seed to seed.

    *Dithered*, with ``u`` uniform in [0, 1) and independent of ``c``, the mantissa rounds up
    with probability equal to its fractional part, so ``E[ĉ] = c`` exactly: no bias, for
    twice the error bound, ``|ĉ − c| < 2^(e − 8) ≤ max_c / 127.5``
    (:data:`RGBE_DITHER_ERROR`). The photon maps dither (:func:`pack_photons`).

    Either way, powers that are already RGBE values (decoded ones) are stored exactly, and
    channels much darker than the largest lose their relative precision (a channel below
    ``2^(e − 9)`` may be stored as 0): the price of sharing the exponent.

    Parameters
    ----------
    power : array_like of shape (N, 3)
        RGB powers, finite and ``>= 0``.
    dither : array_like of shape (N,), optional
        One number in [0, 1) per photon (:func:`position_dither`); round to nearest if None.

    Returns
    -------
    ndarray of uint8, shape (N, 4)
        ``(m_R, m_G, m_B, E)`` per photon; all zero for zero power, and for a power whose
        largest channel is below ``2^-128`` (≈ 2.9e-39, flushed to zero).

    Raises
    ------
    ValueError
        If ``power`` is not (N, 3), holds NaN, infinite or negative values, or a channel of
        ``2^127`` (≈ 1.7e38) or more, which no RGBE byte can hold; or if ``dither`` is not
        (N,) in [0, 1).
    """
    power = _rows("power", power)
    # Column by column: NumPy reduces an axis of length 3 many times slower than it
    # combines three columns.
    r, g, b = power[:, 0], power[:, 1], power[:, 2]
    top = np.maximum(np.maximum(r, g), b)
    low = np.minimum(np.minimum(r, g), b)
    bad = ~(low >= 0) | ~np.isfinite(top)           # NaN fails both comparisons
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ValueError(f"power must be finite and >= 0 in every channel (it is a flux), but {int(bad.sum())} "
                         f"row(s) are not (first bad row: {i}, {power[i]}); fix the photons' power before storing")
    if dither is None:
        u = 0.5
    else:
        u = np.asarray(dither, dtype=np.float64)
        if u.shape != (len(power),) or not ((u >= 0) & (u < 1)).all():
            raise ValueError(f"dither must hold one number in [0, 1) per photon, shape ({len(power)},); got shape "
                             f"{u.shape}")
    _, e = np.frexp(top)                           # top = f · 2^e, f in [0.5, 1)
    e = np.maximum(e, _E_MIN - 1)                  # tiny powers, flushed to zero below
    # 2^(8 − e) puts the top channel in [128, 256); where it rounds up to 256 it takes one
    # exponent more (and its mantissa is then 128).
    e += np.floor(np.ldexp(top, 8 - e) + u) > 255
    if (e > _E_MAX).any():
        i = int(np.flatnonzero(e > _E_MAX)[0])
        raise ValueError(f"power {power[i]} (row {i}) is too large for RGBE, which holds channels below 2^127 "
                         f"(1.7e38); express the scene's light in smaller units")
    live = (top > 0) & (e >= _E_MIN)               # zero and tiny powers stay all-zero
    scale = np.ldexp(np.where(live, 1.0, 0.0), 8 - e)   # exact: a power of two, or 0
    out = np.empty((len(power), 4), dtype=np.uint8)
    out[:, :3] = np.floor(power * scale[:, None] + np.reshape(u, (-1, 1)))
    out[:, 3] = np.where(live, e + _E_BIAS, 0)
    return out


def position_dither(position):
    """One number in [0, 1) per photon, a hash of the bits of its float32 position.

    The dither of :func:`encode_rgbe`: a function of the photon alone (not of its place in
    an array), so a photon packs to the same bytes in any map, and as good as uniform and
    independent of the power (Wellons' ``lowbias32`` integer hash, applied to the three
    coordinates' bits).

    Parameters
    ----------
    position : array_like of shape (N, 3)

    Returns
    -------
    ndarray of float64, shape (N,)
    """
    bits = np.ascontiguousarray(position, dtype=np.float32).view(np.uint32)
    h = bits[:, 0] ^ _mix(bits[:, 1] ^ _mix(bits[:, 2]))
    return _mix(h) * 2.0**-32


def _mix(h):
    """Wellons' lowbias32: a uint32 hash whose output bits each depend on every input bit."""
    h = h ^ (h >> np.uint32(16))
    h = h * np.uint32(0x7FEB352D)
    h = h ^ (h >> np.uint32(15))
    h = h * np.uint32(0x846CA68B)
    return h ^ (h >> np.uint32(16))


def decode_rgbe(rgbe):
    """RGB powers from RGBE bytes: ``c = m_c · 2^(E − 136)``, exactly.

    The exponent byte ``E = 0`` comes with zero mantissas: zero power.

    Parameters
    ----------
    rgbe : array_like of uint8, shape (..., 4)
        ``(m_R, m_G, m_B, E)`` as :func:`encode_rgbe` writes them.

    Returns
    -------
    ndarray of float64, shape (..., 3)
    """
    rgbe = np.asarray(rgbe)
    # One power of two per photon, 2^(E − 136); E = 0 comes with zero mantissas.
    scale = np.ldexp(1.0, rgbe[..., 3].astype(np.int32) - (_E_BIAS + 8))
    return rgbe[..., :3] * scale[..., None]


def encode_direction(direction):
    """Quantise directions to Jensen's two bytes: θ and φ, 256 steps each.

    The unit vector ``u = d / |d|`` has polar angle ``θ = arccos u_z`` in ``[0, π]`` and
    azimuth ``φ = atan2(u_y, u_x)`` in ``(−π, π]``; each goes into one of 256 equal bins:

        i = floor(θ · 256 / π),     j = floor((φ + π) · 256 / (2π)) mod 256.

    Decoding returns the bin's centre, so θ is off by at most half a bin, π/512, and φ by
    at most π/256, which along the circle of latitude ``θ_i`` is an arc of at most
    ``sin θ_i · π/256``: the angle between ``u`` and its decoded direction is at most
    ``π/512 + π/256 = 3π/512`` (1.05°, :data:`DIRECTION_ERROR`). Bins near the poles are
    smaller (the azimuth matters less there), as in Jensen's book.

    Code ``(0, 0)`` is kept for "no direction": a zero vector is stored as it and decodes
    to ``(0, 0, 0)`` (it then faces no surface). A real direction of that bin, within 0.7°
    of +z, is stored in its neighbour ``(0, 1)``, still within the bound.

    Parameters
    ----------
    direction : array_like of shape (N, 3)
        Finite vectors of any length (only their direction is kept).

    Returns
    -------
    ndarray of uint8, shape (N, 2)
        ``(i, j)`` per vector: θ byte, φ byte.

    Raises
    ------
    ValueError
        If ``direction`` is not (N, 3) or holds NaN or infinite values.
    """
    d = _rows("direction", direction)
    if not np.isfinite(d).all():
        i = int(np.flatnonzero(~np.isfinite(d).all(axis=1))[0])
        raise ValueError(f"direction must be finite, but row {i} is {d[i]}; fix it before storing the photons")
    x, y, z = d[:, 0], d[:, 1], d[:, 2]
    with np.errstate(over="ignore", under="ignore"):
        length = np.sqrt(x * x + y * y + z * z)
    # Vectors near 1e-300 or 1e300 underflow or overflow on the way to their length: those
    # few rows (and zero vectors) are scaled by their largest component, which leaves
    # z / |d| as it is.
    odd = ~((length > 1e-150) & (length < 1e150))
    if odd.any():
        big = np.abs(d[odd]).max(axis=1)
        u = d[odd] / np.where(big > 0, big, 1.0)[:, None]
        z = z.copy()
        z[odd] = u[:, 2]
        length[odd] = np.sqrt((u * u).sum(axis=1))
    zero = length == 0
    theta = np.arccos(np.clip(z / np.where(zero, 1.0, length), -1.0, 1.0))
    phi = np.arctan2(y, x)
    # Both angles are >= 0 here, so truncating to an integer is the floor; θ = π and
    # φ = π (the same direction as φ = −π) land in bin 256 and wrap or clip back.
    i = np.minimum((theta * (256 / np.pi)).astype(np.int32), 255)
    j = ((phi + np.pi) * (128 / np.pi)).astype(np.int32) & 255
    out = np.empty((len(d), 2), dtype=np.uint8)
    out[:, 0] = i
    out[:, 1] = j | ((i | j) == 0)                  # (0, 0) is kept for "no direction"
    out[zero] = 0
    return out


@functools.cache
def direction_table():
    """The 256 × 256 decoded directions: row ``i + 256 j`` is the centre of bin ``(i, j)``.

    ``θ_i = (i + ½) π / 256``, ``φ_j = (j + ½) 2π / 256 − π``, and the direction is
    ``(sin θ_i cos φ_j, sin θ_i sin φ_j, cos θ_i)``; row 0 is ``(0, 0, 0)`` (no direction).
    Jensen's book keeps the same table as four of 256 sines and cosines. Row ``i + 256 j``
    is the two bytes ``(i, j)`` read as one little-endian 16-bit number, so decoding is a
    single lookup.

    Returns
    -------
    ndarray of float64, shape (65536, 3)
        Read-only (1.5 MB, computed once per process).
    """
    theta = (np.arange(256) + 0.5) * (np.pi / 256)
    phi = (np.arange(256) + 0.5) * (np.pi / 128) - np.pi
    sin_t, cos_t = np.sin(theta)[None, :], np.cos(theta)[None, :]       # axis 1: i
    cos_p, sin_p = np.cos(phi)[:, None], np.sin(phi)[:, None]           # axis 0: j
    table = np.stack(np.broadcast_arrays(sin_t * cos_p, sin_t * sin_p, cos_t), axis=-1).reshape(-1, 3)
    table[0] = 0.0
    table.flags.writeable = False
    return table


def decode_direction(code):
    """Unit directions from their θ/φ bytes, by one lookup in :func:`direction_table`.

    Parameters
    ----------
    code : array_like of uint8, shape (..., 2)
        ``(i, j)``: the θ byte, then the φ byte.

    Returns
    -------
    ndarray of float64, shape (..., 3)
        The bins' centres (``(0, 0, 0)`` for code ``(0, 0)``).
    """
    code = np.asarray(code, dtype=np.uint8)
    if code.strides[-1:] == (1,):
        index = code.view("<u2")[..., 0]            # the two bytes as i + 256 j
    else:
        index = code[..., 0] + 256 * code[..., 1].astype(np.intp)
    # take() gathers rows 2.5 times faster than fancy indexing (numpy 2.4, a million rows).
    return direction_table().take(index, axis=0)


def pack_photons(position, direction, power, normal=None, surface=None, bounces=None):
    """Photons as :data:`PHOTON_DTYPE` records, the way photon maps and their files keep them.

    Parameters
    ----------
    position, direction, power : array_like of shape (N, 3)
        Checked by the encoders above; positions are rounded to float32, and powers are
        rounded dithered by :func:`position_dither` (unbiased, within max_c / 127.5).
    normal : array_like of shape (N, 3), optional
        Stored like the direction; all-zero codes when not given.
    surface : array_like of shape (N,) int, optional
        The object each photon lies on, ``-1 ... 32767``; ``-1`` when not given.
    bounces : array_like of shape (N,) int, optional
        ``>= 0``; stored up to :data:`MAX_BOUNCES`; 0 when not given.

    Returns
    -------
    ndarray of PHOTON_DTYPE, shape (N,)

    Raises
    ------
    ValueError
        For input an encoder refuses, rows that disagree in number, or a ``surface`` out of
        the int16 range.
    """
    position = _rows("position", position)
    n = len(position)
    records = np.zeros(n, dtype=PHOTON_DTYPE)
    with np.errstate(over="raise"):
        try:
            records["position"] = position
        except FloatingPointError:
            raise ValueError("position has coordinates beyond float32's range (3.4e38); express the scene in "
                             "smaller units") from None
    records["direction"] = encode_direction(_rows("direction", direction, n))
    # Dithered: equal powers (most of a global map's) must not all round the same way.
    records["power"] = encode_rgbe(_rows("power", power, n), position_dither(records["position"]))
    if normal is not None:
        records["normal"] = encode_direction(_rows("normal", normal, n))
    if surface is not None:
        surface = _column("surface", surface, n)
        if len(surface) and (surface.min() < -1 or surface.max() > np.iinfo(np.int16).max):
            raise ValueError(f"surface must be an object index from -1 to 32767, got values from {surface.min()} "
                             f"to {surface.max()}")
        records["surface"] = surface
    else:
        records["surface"] = -1
    if bounces is not None:
        bounces = _column("bounces", bounces, n)
        if len(bounces) and bounces.min() < 0:
            raise ValueError(f"bounces must be >= 0, got {bounces.min()}")
        records["bounces"] = np.minimum(bounces, MAX_BOUNCES)
    return records


#: How each field of a record reads back: field name -> function of the field's raw values.
DECODERS = {
    "position": lambda raw: raw.astype(np.float64),
    "power": decode_rgbe,
    "direction": decode_direction,
    "normal": decode_direction,
    "surface": lambda raw: raw.astype(np.int64),
    "bounces": lambda raw: raw.astype(np.int64),
}


def _rows(name, array, n=None):
    """``array`` as float64 of shape (N, 3) (and N = n when given), or a clear ValueError."""
    try:
        out = np.asarray(array, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a numeric array of shape (N, 3) ({exc})") from None
    if out.ndim != 2 or out.shape[1] != 3:
        raise ValueError(f"{name} must have shape (N, 3), one row per photon, but has shape {out.shape}")
    if n is not None and len(out) != n:
        raise ValueError(f"{name} must have one row per photon: position has {n} rows but {name} has {len(out)}")
    return out


def _column(name, array, n):
    out = np.asarray(array)
    if out.shape != (n,) or (n and out.dtype.kind not in "iu"):
        raise ValueError(f"{name} must be whole numbers of shape ({n},), one per photon, got {out.dtype} "
                         f"of shape {out.shape}")
    return out.astype(np.int64)
