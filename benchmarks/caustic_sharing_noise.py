"""The caustics term's own noise with and without shared caustic estimates (docs/performance.md,
"Goal 5: caustics shared where a pixel lies well inside the disc").

One set of photon maps (200 000 + 50 000, seed 0) is rendered four times, caustics term only,
at SIZE x SIZE with the default settings: twice with every sample's own estimate (render
seeds 1 and 2) and twice shared (seeds 1 and 3). Printed: the rms of the difference of two
renders over the mean, over all but the brightest 1 % of pixels. The photons are the same, so
this is the rendering's own noise, not the photon map's.

    python benchmarks/caustic_sharing_noise.py box 256
    python benchmarks/caustic_sharing_noise.py fractal_box 256
"""

import sys

import numpy as np

from photonlab.render.renderer import render, settings_for
from photonlab.scenes import load_scene
from photonlab.tracer import trace_photons


def main(scene_name="box", size=256):
    scene = load_scene(scene_name)
    maps = trace_photons(scene, 200_000, 50_000, rng=0, workers=2)
    images = {}
    for name, seed, once in (("every1", 1, False), ("every2", 2, False), ("shared1", 1, True), ("shared3", 3, True)):
        s = settings_for("default", width=size, height=size, terms=("caustics",), seed=seed,
                         shade_once_per_pixel=once)
        images[name] = render(scene, s, maps=maps).terms["caustics"]
    lum = sum(images.values()).mean(axis=2)
    keep = lum <= np.percentile(lum, 99)
    mean = images["every1"][keep].mean()

    def rms(a, b):
        return np.sqrt(((images[a] - images[b])[keep] ** 2).mean()) / mean

    print(f"{scene_name} {size}x{size}: means over every1's", {k: round(float(v.mean() / images['every1'].mean()), 5)
                                                            for k, v in images.items()})
    print(f"  every1-every2 {rms('every1', 'every2'):.4f}  shared1-every2 {rms('shared1', 'every2'):.4f}  "
          f"shared3-every2 {rms('shared3', 'every2'):.4f}  shared1-shared3 {rms('shared1', 'shared3'):.4f}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "box", int(sys.argv[2]) if len(sys.argv) > 2 else 256)
