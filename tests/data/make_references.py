"""Regenerate the path-traced ground truth the rendering tests compare against.

    python tests/data/make_references.py            # all scenes, 4096 samples per pixel

For each scene it writes ``tests/data/<scene>_path_64.npz`` with

- ``image`` (64, 64, 3) float32: linear radiance by brute-force path tracing
  (``photonlab render SCENE --method path``), converged to about 1 % per 8 × 8 block;
- ``light`` (64, 64) bool: pixels that see a light source, directly or through mirrors and
  glass (the tests leave the blocks holding them out of the block-by-block comparison);
- ``spp``, ``seed``: how it was made.

The Cornell box's 256² reference of the figures (``cornell_path_256.npz``, with its measured
noise) is made by ``python -m photonlab.figures.reference`` (photonlab's paths) and
``python -m photonlab.bench_mitsuba reference --scene cornell`` (Mitsuba's), combined with
``python -m photonlab.figures.reference --combine``; that module's docstring gives the runs.
"""

import sys
import time
from pathlib import Path

import numpy as np

from photonlab.figures.reference import light_mask
from photonlab.render.renderer import render, settings_for
from photonlab.scenes import load_scene

HERE = Path(__file__).parent
SIZE = 64


def main(scenes=("cornell", "box"), spp=4096, seed=2024):
    for name in scenes:
        t0 = time.perf_counter()
        scene = load_scene(name)
        result = render(scene, settings_for("default", width=SIZE, height=SIZE, spp=spp, seed=seed, method="path"))
        np.savez_compressed(HERE / f"{name}_path_{SIZE}.npz", image=result.image.astype(np.float32),
                            light=light_mask(scene, SIZE), spp=spp, seed=seed)
        print(f"{name}: {spp} spp in {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main(spp=int(sys.argv[1]) if len(sys.argv) > 1 else 4096)
