# ---
# jupyter:
#   jupytext:
#     formats: py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # Lesson 10 — The two passes together
#
# Pass 1: your stages of lessons 01–05 (emission, scattering, Russian roulette, the BRDF,
# storage) trace photons through the Box into the global and the caustics map. Pass 2: the
# reference renderer turns the maps into the four terms. Every stage you have filled in is
# used; the reference stands in for the others (the lines below say which).

# %%
import matplotlib.pyplot as plt
import numpy as np

from photonlab.grading.lesson_tools import exercise_or_reference, figure_path
from photonlab.grading.scenes import box
from photonlab.grading.suites.two_passes import GROUPS
from photonlab.pipeline import Pipeline
from photonlab.tracer import trace_photons

HERE = globals().get("__file__")
fns = exercise_or_reference("10_two_passes", HERE)
stages = {stage: getattr(fns, fn) for g in GROUPS.values() for fn, stage in g.items()
          if fns.source[fn] == "yours"}
pipeline = Pipeline(**stages)
print("your stages in the pipeline:", ", ".join(stages) or "none yet")

# %% [markdown]
# ## Pass 1: photon tracing
#
# The global map holds every photon at a diffuse surface; the caustics map the photons that
# came through the mirror or the glass sphere.

# %%
scene = box()
maps = trace_photons(scene, 20_000, 10_000, rng=np.random.default_rng(0), pipeline=pipeline)
fig = plt.figure(figsize=(14, 4.5))
ax = fig.add_subplot(1, 3, 1)
g, c = maps.global_map, maps.caustic_map
ax.scatter(g.position[:, 0], g.position[:, 2], s=0.3, c="0.4", label=f"global ({len(g)})")
ax.scatter(c.position[:, 0], c.position[:, 2], s=0.3, c="C3", label=f"caustics ({len(c)})")
ax.set_title("the photons, seen from above (x, z)")
ax.set_aspect("equal")
ax.legend(markerscale=20, fontsize=8)

# %% [markdown]
# ## Pass 2: rendering
#
# Direct light by shadow rays, the mirror and the glass by recursion, caustics from the
# caustics map, indirect light by final gathering from the global map (with the irradiance
# cache of lesson 08).

# %%
from photonlab.render.renderer import render, settings_for  # noqa: E402
from photonlab.render.tonemap import auto_exposure, to_srgb  # noqa: E402

result = render(scene, settings_for("draft", width=64, height=64), maps=maps)
exposure = auto_exposure(result.image)
ax = fig.add_subplot(1, 3, 2)
ax.imshow(to_srgb(result.image, exposure))
ax.set_title("the Box from your photon maps")
ax.axis("off")
ax = fig.add_subplot(1, 3, 3)
ax.imshow(to_srgb(np.concatenate([result.terms[t] for t in ("direct", "specular", "caustics", "indirect")], axis=1),
                  exposure))
ax.set_title("direct | specular | caustics | indirect")
ax.axis("off")
fig.tight_layout()
out = figure_path("two_passes.png", HERE)
fig.savefig(out, dpi=72)
print("saved", out)

# %% [markdown]
# Now run `photonlab check two_passes`: your maps against the reference's, and the image.
