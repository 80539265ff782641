"""The measurement tool of photonlab.figures.accuracy compares what it should, against the
committed path-traced reference of the Cornell box at 256²."""

import numpy as np

from photonlab.figures.accuracy import SIZE, compare, load_reference


def test_the_reference_is_converged():
    ref = load_reference()
    assert ref["image"].shape == (SIZE, SIZE, 3) and ref["image"].dtype == np.float32
    sees = ref["light"].reshape(32, 8, 32, 8).any(axis=(1, 3))
    noise = ref["block_noise"][~sees]
    # Its own noise per 8 × 8 block: in every block under an eighth of the 4 % the figures
    # are held to, so that three of its standard errors still leave most of the bound to
    # the renderer. 9 424 photonlab and 16 384 Mitsuba paths per pixel: worst 0.39 %, median
    # 0.07 %. With photonlab's 9 424 alone the worst was 0.67 %, at 4 912 0.93 %, and the
    # blocks where the reference itself was 1.5 % off were the "persistent" errors of the
    # figures' Cornell box at the short block's foot.
    assert np.median(noise) < 0.001 and noise.max() < 0.005
    assert int(ref["spp"]) >= 9424 and ref["mitsuba_spp"] >= 16384


def test_two_independent_path_tracers_agree_block_by_block():
    # photonlab's path tracer and Mitsuba 3's share no code (the scene is exported to
    # Mitsuba's own dict: bench_mitsuba.mitsuba_scene); each block's difference over the
    # two renders' joint noise is N(0, 1) if neither has a bias. Over the 1 006 blocks
    # that do not see the light: chi² 989 (p = 0.64), largest |z| 3.25, mean -0.004 %.
    # A render 0.1 % too bright across the image gives chi² 1 765 (p = 3e-44).
    from photonlab.figures.accuracy import reference_file
    from photonlab.figures.reference import agreement

    with np.load(reference_file()) as f:
        b = {k: f[k] for k in ("mean_ours", "var_ours", "mean_theirs", "var_theirs", "light")}
    sees = b["light"].reshape(32, 8, 32, 8).any(axis=(1, 3))
    r = agreement(b["mean_ours"], b["var_ours"], b["mean_theirs"], b["var_theirs"], ~sees)
    assert r["dof"] == 1006
    # One test at the 0.1 % level; |z| of the largest of 1 006 normal blocks is below 4.0
    # with probability 0.94.
    assert r["p"] > 0.001 and np.abs(r["z"]).max() < 4.0
    assert abs(r["mean_difference"]) < 0.001
    # Power: the same blocks with photonlab's render 0.1 % brighter are refused.
    biased = agreement(b["mean_ours"] * 1.001, b["var_ours"], b["mean_theirs"], b["var_theirs"], ~sees)
    assert biased["p"] < 1e-6


def test_compare_finds_a_block_error_and_the_mean():
    ref = load_reference()
    image, light = ref["image"], ref["light"]
    same = compare(image, image, light, ref["block_noise"])
    assert abs(same["mean_error"]) < 1e-6 and same["worst"] < 1e-6
    assert abs(compare(image * 1.02, image, light)["mean_error"] - 0.02) < 1e-6
    # One 8 × 8 block 10 % too bright (away from the light) is found, where it is.
    r, c = np.argwhere(~light.reshape(32, 8, 32, 8).any(axis=(1, 3)))[100]
    bad = image.copy()
    bad[8 * r:8 * r + 8, 8 * c:8 * c + 8] *= 1.1
    found = compare(bad, image, light)
    assert abs(found["worst"] - 0.1) < 1e-4 and found["worst_block"] == (r, c)
