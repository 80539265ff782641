"""Two independent references of one image combined block by block (photonlab.figures.reference
--combine): unbiased, with the noise it claims, and the check that the two renders agree."""

import numpy as np
import pytest
from scipy import stats

from photonlab.figures.reference import BLOCK, agreement, combine, write_combined

S = 32
G = S // BLOCK


def _truth():
    # A smooth image with a dark corner: blocks whose relative noise differs by 10×.
    y, x = np.mgrid[0:S, 0:S] / S
    base = 0.02 + 0.3 * x * y
    return np.stack([base, 0.8 * base, 0.5 * base], axis=-1)


def _noisy(truth, pixel_sd, rng):
    """A render: each pixel's RGB off by one shared relative error (the channels of one path
    are correlated), of standard deviation ``pixel_sd`` (S, S) on the RGB sum."""
    e = rng.standard_normal((S, S)) * pixel_sd / truth.sum(axis=-1)
    return truth * (1 + e)[..., None]


def _inputs(rng, sd_a, sd_b):
    truth = _truth()
    a = _noisy(truth, sd_a, rng)
    b = _noisy(truth, sd_b, rng)
    n = BLOCK * BLOCK
    mean_a = a.sum(-1).reshape(G, BLOCK, G, BLOCK).mean(axis=(1, 3))
    # The block noise a reference file records: the known variance of each block's mean.
    var_a = (sd_a ** 2).reshape(G, BLOCK, G, BLOCK).sum(axis=(1, 3)) / n ** 2
    ours = {"image": a, "block_noise": np.sqrt(var_a) / mean_a}
    theirs = {"image": b, "variance_sum": sd_b ** 2}
    return truth, ours, theirs


def test_combined_blocks_are_unbiased_and_as_noisy_as_they_claim():
    rng = np.random.default_rng(11)
    y, x = np.mgrid[0:S, 0:S] / S
    # One render noisier on the left, the other at the bottom: every block its own weights.
    sd_a = 0.004 * (1 + 9 * (x < 0.5))
    sd_b = 0.004 * (1 + 9 * (y > 0.5))
    truth = _truth().sum(-1).reshape(G, BLOCK, G, BLOCK).mean(axis=(1, 3))
    errors, claimed = [], []
    for _ in range(400):
        _, ours, theirs = _inputs(rng, sd_a, sd_b)
        image, noise, _ = combine(ours, theirs)
        mean = image.sum(-1).reshape(G, BLOCK, G, BLOCK).mean(axis=(1, 3))
        errors.append(mean - truth)
        claimed.append(noise * mean)
    errors, claimed = np.array(errors), np.array(claimed)
    sd = claimed.mean(axis=0)
    # Unbiased: each block's mean error over 400 repetitions within 4 standard errors
    # (16 blocks: a two-sided 4-sigma bound has a family-wise false alarm of 0.1 %).
    z = errors.mean(axis=0) / (sd / np.sqrt(400))
    assert np.abs(z).max() < 4
    # The claimed noise is the scatter: the sample variance of 400 draws is within 20 % of
    # the claim (its relative standard error is sqrt(2 / 399) = 7 %: three of them).
    ratio = errors.var(axis=0, ddof=1) / sd ** 2
    assert np.all(np.abs(ratio - 1) < 0.21)
    # And below either render's own: where one is 10× noisier, the other decides.
    _, ours, theirs = _inputs(rng, sd_a, sd_b)
    image, noise, blocks = combine(ours, theirs)
    mean = image.sum(-1).reshape(G, BLOCK, G, BLOCK).mean(axis=(1, 3))
    assert np.all(noise * mean <= np.sqrt(np.minimum(blocks["var_ours"], blocks["var_theirs"])) + 1e-15)


def test_equal_renders_combine_to_themselves_and_black_blocks_stay_black():
    rng = np.random.default_rng(2)
    truth, ours, theirs = _inputs(rng, np.full((S, S), 0.001), np.full((S, S), 0.001))
    theirs["image"] = ours["image"].copy()
    ours["image"][:BLOCK, :BLOCK] = 0.0
    theirs["image"][:BLOCK, :BLOCK] = 0.0
    theirs["variance_sum"][:BLOCK, :BLOCK] = 0.0
    ours["block_noise"][0, 0] = 0.0
    image, noise, _ = combine(ours, theirs)
    np.testing.assert_allclose(image, ours["image"], rtol=1e-6, atol=0)
    assert np.all(np.isfinite(noise)) and noise[0, 0] == 0.0


def test_mismatched_sizes_are_refused_by_name():
    rng = np.random.default_rng(3)
    _, ours, theirs = _inputs(rng, np.full((S, S), 0.001), np.full((S, S), 0.001))
    theirs["image"] = theirs["image"][:16, :16]
    with pytest.raises(ValueError, match="same"):
        combine(ours, theirs)


def test_agreement_is_a_chi_square_that_finds_a_biased_render():
    rng = np.random.default_rng(5)
    g = 32
    mean = np.full((g, g), 1.0)
    var = np.full((g, g), 1e-4)
    ps = []
    for _ in range(200):
        a = mean + rng.standard_normal((g, g)) * 1e-2
        b = mean + rng.standard_normal((g, g)) * 1e-2
        ps.append(agreement(a, var, b, var)["p"])
    # Unbiased renders: p is uniform (Kolmogorov–Smirnov at the 1 % level).
    assert stats.kstest(ps, "uniform").pvalue > 0.01
    # A 2 % bias in one quadrant (one standard error of a block) is found.
    a = mean + rng.standard_normal((g, g)) * 1e-2
    b = mean + rng.standard_normal((g, g)) * 1e-2
    a[:16, :16] *= 1.02
    r = agreement(a, var, b, var)
    assert r["p"] < 1e-6 and r["dof"] == g * g
    keep = np.zeros((g, g), bool)
    keep[16:, 16:] = True
    assert agreement(a, var, b, var, keep)["dof"] == 256


def test_write_combined_refuses_a_mitsuba_file_without_the_sum_variance(tmp_path):
    rng = np.random.default_rng(4)
    _, ours, theirs = _inputs(rng, np.full((S, S), 0.001), np.full((S, S), 0.001))
    np.savez(tmp_path / "ours.npz", **ours, light=np.zeros((S, S), bool), spp=16, seed=1)
    np.savez(tmp_path / "theirs.npz", image=theirs["image"], spp=16)
    out = tmp_path / "out.npz"
    with pytest.raises(SystemExit, match="variance_sum"):
        write_combined(tmp_path / "ours.npz", tmp_path / "theirs.npz", out)
    assert not out.exists()
    np.savez(tmp_path / "theirs.npz", **theirs, spp=16)
    agree = write_combined(tmp_path / "ours.npz", tmp_path / "theirs.npz", out)
    with np.load(out) as f:
        assert int(f["mitsuba_spp"]) == 16 and f["image"].shape == (S, S, 3)
    assert agree["dof"] == G * G
