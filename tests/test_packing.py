"""The compact photon (photonlab/photonmap/packing.py): round trips over the whole domain,
within the bounds the format implies, and the radiance estimate from a packed map against the
same estimate from float64 photons."""

import numpy as np
import pytest

from photonlab.photonmap import PhotonMap
from photonlab.photonmap.packing import (DECODERS, DIRECTION_ERROR, MAX_BOUNCES, PHOTON_DTYPE, RGBE_DITHER_ERROR,
                                         RGBE_REL_ERROR, decode_direction, decode_rgbe, direction_table,
                                         encode_direction, encode_rgbe, pack_photons, position_dither)
from photonlab.render.estimate import irradiance_estimate, radiance_estimate


def test_the_record_is_24_bytes_without_padding():
    assert PHOTON_DTYPE.itemsize == 24
    assert sum(PHOTON_DTYPE[f].itemsize for f in PHOTON_DTYPE.names) == 24


# ----------------------------------------------------------------------------- RGBE power

def _powers(rng, n=20_000):
    """Powers over the whole range: every decade 1e-30 ... 1e30, channels of their own
    decades, zero channels, grey, single channels and the top step's rounding edge."""
    top = 10.0 ** rng.uniform(-30, 30, (n, 1))
    rows = [top * rng.random((n, 3)),                                 # channels of one decade
            10.0 ** rng.uniform(-30, 30, (n, 3)),                     # each channel its own
            np.repeat(top, 3, axis=1),                                # grey
            top * np.eye(3)[rng.integers(0, 3, n)],                   # one channel only
            np.ldexp(np.full((n, 3), 255.5), rng.integers(-130, 110, (n, 1))) * [1, 0.5, 0.999999],
            np.ldexp(np.nextafter(255.5, 0) * np.ones((n, 3)), rng.integers(-130, 110, (n, 1))),
            np.ldexp(np.ones((n, 3)), rng.integers(-127, 126, (n, 1))),  # powers of two
            np.zeros((4, 3))]
    return np.concatenate(rows)


def test_rgbe_round_trip_is_within_half_a_step_of_the_largest_channel():
    power = _powers(np.random.default_rng(1))
    back = decode_rgbe(encode_rgbe(power))
    top = power.max(axis=1, keepdims=True)
    # Round to nearest: half a step of the 8-bit mantissa, 2^(e - 9) <= max / 255.5. The
    # decode is exact, so the bound holds with no slack at all.
    err = np.abs(back - power)
    assert np.all(err <= RGBE_REL_ERROR * top)
    # ... and it is the bound, not a loose one.
    assert err.max(axis=1).max() > 0 and (err / np.where(top > 0, top, 1)).max() > 0.95 * RGBE_REL_ERROR
    np.testing.assert_array_equal(back[top[:, 0] == 0], 0.0)
    # The largest channel keeps its relative precision, at every scale.
    assert np.all(np.abs(back.max(axis=1) - top[:, 0]) <= RGBE_REL_ERROR * top[:, 0])


def test_dithered_rgbe_is_within_a_step_of_the_largest_channel():
    rng = np.random.default_rng(7)
    power = _powers(rng)
    u = rng.random(len(power))
    back = decode_rgbe(encode_rgbe(power, u))
    top = power.max(axis=1, keepdims=True)
    err = np.abs(back - power)
    assert np.all(err <= RGBE_DITHER_ERROR * top * (1 + 1e-12))
    assert (err / np.where(top > 0, top, 1)).max() > 0.9 * RGBE_DITHER_ERROR
    np.testing.assert_array_equal(back[top[:, 0] == 0], 0.0)
    with pytest.raises(ValueError, match=r"dither must hold one number in \[0, 1\) per photon"):
        encode_rgbe(power[:3], [0.1, 0.5, 1.0])


def test_rgbe_rounding_has_no_bias():
    # Rounding to nearest errs both ways: over powers spread across their steps the signed
    # error of the largest channel averages to zero (floor, Ward's encoder, is 1/2 step low).
    rng = np.random.default_rng(2)
    power = rng.uniform(0.5, 1.0, (200_000, 3)) * 10.0 ** rng.uniform(-3, 3, (200_000, 1))
    top = power.max(axis=1)
    rel = (decode_rgbe(encode_rgbe(power)).max(axis=1) - top) / top
    assert abs(rel.mean()) < 4 * rel.std() / np.sqrt(len(rel))


def test_dithered_rgbe_has_no_bias_for_equal_powers():
    # A global map's direct hits all carry Φ / N: rounded to nearest they all err alike,
    # dithered by their positions they average to the power itself.
    rng = np.random.default_rng(8)
    n = 100_000
    position = rng.random((n, 3)) * 500
    u = position_dither(position)
    assert u.shape == (n,) and u.min() >= 0 and u.max() < 1
    hist = np.bincount((u * 16).astype(int), minlength=16)
    assert np.abs(hist - n / 16).max() < 5 * np.sqrt(n / 16)             # as good as uniform
    for value in ([1 / 3, 0.3, 0.11], [0.7, 0.55, 0.05], [1e-6 * np.pi, 1e-6 * np.e, 1e-6]):
        power = np.tile(value, (n, 1))
        nearest = decode_rgbe(encode_rgbe(power[:1]))[0]
        dithered = decode_rgbe(encode_rgbe(power, u)).mean(axis=0)
        step = 2.0 ** (np.frexp(max(value))[1] - 8)
        # The mean of n dithered roundings is within a few standard errors (step / sqrt(12 n)).
        assert np.all(np.abs(dithered - value) <= 5 * step / np.sqrt(12 * n))
        assert np.abs(nearest - value).max() > 20 * step / np.sqrt(12 * n)   # where nearest is off


def test_rgbe_exact_values_stay_exact_and_decoding_is_idempotent():
    exact = np.array([[1.0, 0.5, 0.25], [3.0, 0.0, 1.0], [2.0**-120, 0, 0], [255 * 2.0**100, 1 * 2.0**100, 0]])
    np.testing.assert_array_equal(decode_rgbe(encode_rgbe(exact)), exact)
    rng = np.random.default_rng(3)
    codes = rng.integers(0, 256, (50_000, 4)).astype(np.uint8)
    rows = np.arange(len(codes))
    codes[rows, rng.integers(0, 3, len(codes))] = 0                   # zero channels too
    codes[rows, rng.integers(0, 3, len(codes))] = rng.integers(128, 256, len(codes))   # a full top step
    codes[:, 3] = rng.integers(1, 256, len(codes))        # every exponent the encoder writes
    np.testing.assert_array_equal(encode_rgbe(decode_rgbe(codes)), codes)
    np.testing.assert_array_equal(encode_rgbe(decode_rgbe(codes), rng.random(len(codes))), codes)


def test_rgbe_range_limits():
    # Below 2^-128 a power is stored as zero; from 2^127 on it cannot be stored.
    np.testing.assert_array_equal(encode_rgbe([[2.0**-129, 0, 0], [1e-300, 1e-310, 0]]), 0)
    assert decode_rgbe(encode_rgbe([[2.0**-128, 0, 0]]))[0, 0] == 2.0**-128
    assert decode_rgbe(encode_rgbe([[1e38, 0, 0]]))[0, 0] == pytest.approx(1e38, rel=RGBE_REL_ERROR)
    with pytest.raises(ValueError, match="too large for RGBE.*2\\^127"):
        encode_rgbe([[1.0, 1.0, 2.0**127]])
    assert encode_rgbe(np.zeros((0, 3))).shape == (0, 4)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf, -1e-3])
def test_rgbe_refuses_what_is_no_power(bad):
    power = np.ones((5, 3))
    power[3, 1] = bad
    with pytest.raises(ValueError, match=r"power must be finite and >= 0.*first bad row: 3"):
        encode_rgbe(power)
    with pytest.raises(ValueError, match=r"power must have shape \(N, 3\)"):
        encode_rgbe(np.ones(3))


# ------------------------------------------------------------------------ θ/φ directions

def _angle(a, b):
    return np.arctan2(np.linalg.norm(np.cross(a, b), axis=1), np.einsum("ij,ij->i", a, b))


def _directions(rng, n=50_000):
    axes = np.concatenate([np.eye(3), -np.eye(3)])
    signs = np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).reshape(3, -1).T
    near_poles = np.column_stack([rng.normal(0, 1e-3, (2000, 2)), np.where(rng.random(2000) < 0.5, 1, -1)])
    d = np.concatenate([rng.standard_normal((n, 3)), axes, signs, near_poles,
                        axes + rng.normal(0, 1e-9, (6, 3))])
    scale = 10.0 ** rng.uniform(-300, 300, (len(d), 1))       # tiny and huge vectors
    return d * scale, d / np.linalg.norm(d, axis=1, keepdims=True)


def test_directions_round_trip_within_the_bin_bound():
    d, unit = _directions(np.random.default_rng(4))
    back = decode_direction(encode_direction(d))
    np.testing.assert_allclose(np.linalg.norm(back, axis=1), 1.0, rtol=1e-14)
    angle = _angle(back, unit)
    # Half a θ bin along the meridian plus half a φ bin along the circle of latitude.
    assert angle.max() <= DIRECTION_ERROR
    # Per angle: θ within half a bin, φ within half a bin (where φ means anything).
    theta, theta_back = np.arccos(np.clip(unit[:, 2], -1, 1)), np.arccos(np.clip(back[:, 2], -1, 1))
    assert np.abs(theta - theta_back).max() <= np.pi / 512 + 1e-12
    away = np.sin(theta) > 0.05
    dphi = np.angle(np.exp(1j * (np.arctan2(unit[:, 1], unit[:, 0]) - np.arctan2(back[:, 1], back[:, 0]))))
    assert np.abs(dphi[away]).max() <= np.pi / 256 + 1e-12


def test_every_direction_code_decodes_and_encodes_back_to_itself():
    codes = np.stack(np.meshgrid(np.arange(256), np.arange(256), indexing="ij"), axis=-1).reshape(-1, 2)
    codes = codes.astype(np.uint8)
    np.testing.assert_array_equal(encode_direction(decode_direction(codes)), codes)
    table = direction_table()
    assert table.shape == (65536, 3) and not table.flags.writeable


def test_zero_vectors_stay_zero_and_bad_directions_are_refused():
    code = encode_direction([[0.0, 0, 0], [0, 0, 1], [1e-3, 1e-3, 1]])
    np.testing.assert_array_equal(code[0], [0, 0])
    assert (code[1:] != 0).any(axis=1).all()        # code (0, 0) is only "no direction"
    np.testing.assert_array_equal(decode_direction(code[:1]), 0.0)
    for bad in (np.nan, np.inf):
        with pytest.raises(ValueError, match="direction must be finite, but row 1"):
            encode_direction([[0, 0, 1], [bad, 0, 1]])


# ---------------------------------------------------------------------------- the records

def test_pack_photons_keeps_every_field():
    rng = np.random.default_rng(5)
    n = 1000
    position = rng.uniform(-1e3, 1e3, (n, 3))
    direction, normal = rng.standard_normal((n, 3)), rng.standard_normal((n, 3))
    power = rng.random((n, 3)) * 1e-6
    surface = rng.integers(-1, 32768, n)
    bounces = rng.integers(0, 100_000, n)
    rec = pack_photons(position, direction, power, normal, surface, bounces)
    assert rec.dtype == PHOTON_DTYPE and rec.nbytes == 24 * n
    np.testing.assert_array_equal(DECODERS["position"](rec["position"]), position.astype(np.float32))
    np.testing.assert_array_equal(DECODERS["surface"](rec["surface"]), surface)
    np.testing.assert_array_equal(DECODERS["bounces"](rec["bounces"]), np.minimum(bounces, MAX_BOUNCES))
    assert _angle(DECODERS["normal"](rec["normal"]), normal / np.linalg.norm(normal, axis=1)[:, None]).max() \
        <= DIRECTION_ERROR
    # Decoded photons pack to the same bytes: a map read from a file packs as it was.
    again = pack_photons(*(DECODERS[f](rec[f]) for f in ("position", "direction", "power", "normal", "surface",
                                                         "bounces")))
    assert again.tobytes() == rec.tobytes()
    defaults = pack_photons(position, direction, power)
    assert (defaults["surface"] == -1).all() and (defaults["bounces"] == 0).all()


def test_pack_photons_refuses_what_it_cannot_keep():
    good = np.ones((4, 3))
    with pytest.raises(ValueError, match="surface must be an object index from -1 to 32767"):
        pack_photons(good, good, good, surface=[0, 1, 2, 40_000])
    with pytest.raises(ValueError, match="bounces must be >= 0"):
        pack_photons(good, good, good, bounces=[0, 1, -2, 3])
    with pytest.raises(ValueError, match="beyond float32's range"):
        pack_photons(good * 1e39, good, good)
    with pytest.raises(ValueError, match="one row per photon: position has 4 rows but power has 3"):
        pack_photons(good, good, good[:3])


def test_photon_map_refuses_negative_power():
    with pytest.raises(ValueError, match="power must be finite and >= 0"):
        PhotonMap(np.zeros((3, 3)), np.ones((3, 3)), [[1, 1, 1], [1, -1, 1], [0, 0, 0]])


# -------------------------------------------------------------- the estimate, packed or not

class Float64Map:
    """The same photons kept as float64, searched by the packed map's tree: the estimate
    code reads exactly these attributes."""

    def __init__(self, packed, direction, power, normal=None):
        self.nearest, self.position = packed.nearest, np.asarray(packed.position)
        self.direction, self.power, self.normal, self.surface = direction, power, normal, None

    def __len__(self):
        return len(self.position)

    def take(self, index):
        from types import SimpleNamespace

        return SimpleNamespace(**{f: None if getattr(self, f) is None else getattr(self, f)[index]
                                  for f in ("position", "direction", "power", "normal", "surface")})


def _plane_photons(rng, n=20_000):
    """Photons on z = 0 and on a wall x = 0 beside it, with powers over six decades and
    channels of their own; positions already float32 (kept exactly) and directions at
    least 5.7° from grazing, so that only the power's rounding can change an estimate."""
    xy = rng.random((n, 2)).astype(np.float32).astype(np.float64)
    position = np.column_stack([xy, np.zeros(n)])
    wall = rng.random(n) < 0.1
    position[wall] = np.column_stack([np.zeros(wall.sum()), xy[wall]])
    normal = np.where(wall[:, None], [1.0, 0, 0], [0, 0, 1.0])
    direction = rng.standard_normal((n, 3))
    direction /= np.linalg.norm(direction, axis=1, keepdims=True)
    cos = np.einsum("ij,ij->i", direction, normal)
    direction += normal * (np.sign(cos) * np.maximum(np.abs(cos), 0.1) - cos)[:, None]   # >= 5.7° off
    direction[rng.random(n) < 0.85] *= -1     # most arrive from the front
    power = rng.random((n, 3)) * 10.0 ** rng.uniform(-3, 3, (n, 1)) / n
    return position, direction, power, normal


@pytest.mark.parametrize("filt", ["none", "cone", "gaussian"])
def test_packed_estimate_equals_the_float64_one_within_the_rgbe_bound(filt):
    rng = np.random.default_rng(6)
    position, direction, power, normal = _plane_photons(rng)
    packed = PhotonMap(position, direction, power, normal=normal)
    # Same tree, same photons, same r: the facing and surface tests decide alike (5.7° from
    # grazing, normals 90° apart), so the estimates differ only by the stored powers.
    exact = Float64Map(packed, direction, power, normal)
    np.testing.assert_array_equal(exact.position, position)
    m = 400
    points = np.column_stack([rng.uniform(0.05, 0.95, (m, 2)), np.zeros(m)])
    up = np.tile([0.0, 0, 1], (m, 1))
    rho = rng.uniform(0.1, 0.9, (m, 3))
    for k, radius in ((50, np.inf), (200, 0.05)):
        got = radiance_estimate(packed, points, up, rho, k, radius, filt, 1.1)
        want = radiance_estimate(exact, points, up, rho, k, radius, filt, 1.1)
        # Every channel of every photon is within max_c Φ_p / 127.5 of its own (dithered
        # RGBE), so the sum is within the estimate of those maxima over 127.5 (w_p >= 0).
        top = Float64Map(packed, direction, np.repeat(power.max(axis=1, keepdims=True), 3, axis=1), normal)
        bound = rho / np.pi * irradiance_estimate(top, points, up, k, radius, filt, 1.1)[0] * RGBE_DITHER_ERROR
        assert np.all(np.abs(got - want) <= bound * (1 + 1e-9) + 1e-300)
        assert np.abs(got - want).max() > 0 and (want > 0).mean() > 0.99


def test_take_reads_the_same_photons_as_the_columns():
    rng = np.random.default_rng(12)
    position, direction, power, normal = _plane_photons(rng, 500)
    with_normal = PhotonMap(position, direction, power, normal=normal, surface=rng.integers(0, 3, 500))
    bare = PhotonMap(position, direction, power)
    for index in (rng.integers(0, 500, 64), rng.integers(0, 500, (7, 5)), np.zeros(0, np.intp)):
        rows = with_normal.take(index)
        for name in ("position", "direction", "power", "normal", "surface"):
            assert np.array_equal(getattr(rows, name), getattr(with_normal, name)[index]), name
        assert bare.take(index).normal is None and bare.take(index).surface is None
        assert np.array_equal(bare.take(index).power, bare.power[index])
    with pytest.raises(AttributeError):
        with_normal.take(index).colour
