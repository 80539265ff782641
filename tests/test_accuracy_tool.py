"""The measurement tool of photonlab.figures.accuracy compares what it should."""

import numpy as np

from photonlab.figures.accuracy import compare, reference


def test_compare_finds_a_block_error_and_the_mean():
    ref, light = reference("cornell")
    image = np.repeat(np.repeat(ref, 4, axis=0), 4, axis=1)      # the reference at 256²
    same = compare(image, ref, light)
    assert abs(same["mean_ratio"] - 1) < 1e-6 and all(b["worst"] < 1e-5 for b in same["blocks"])
    brighter = compare(image * 1.02, ref, light)
    assert abs(brighter["mean_ratio_without_light"] - 1.02) < 1e-6
    # One 8 × 8 block 10 % too bright (away from the light) is found at that block size.
    r, c = np.argwhere(~light.reshape(32, 2, 32, 2).any(axis=(1, 3)))[100]
    bad = image.copy()
    bad[8 * r:8 * r + 8, 8 * c:8 * c + 8] *= 1.1
    blocks = {b["block_px"]: b for b in compare(bad, ref, light)["blocks"]}
    assert abs(blocks[8]["worst"] - 0.1) < 1e-4 and blocks[32]["worst"] < 0.03
