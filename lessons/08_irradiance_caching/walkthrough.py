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
# # Lesson 08 — Irradiance caching
#
# Final gathering is expensive, and indirect irradiance changes slowly: compute it at a
# sparse set of *records* and interpolate (Ward, Rubinstein and Clear 1988). A record i is
# valid at x where its weight
#
# $w_i(x, \vec n) = \dfrac{1}{\frac{|x - x_i|}{R_i} + \sqrt{1 - \vec n\cdot\vec n_i}} > \dfrac1a$,
#
# and $E(x) = \sum w_i E_i / \sum w_i$. This walkthrough fills a cache over a floor lit by a
# point light with *your* interpolation (the reference's until yours is filled in).

# %%
import matplotlib.pyplot as plt
import numpy as np

from photonlab.grading.lesson_tools import exercise_or_reference, figure_path
from photonlab.grading.suites.irradiance_caching import SIDE, _field, _fill

HERE = globals().get("__file__")
fns = exercise_or_reference("08_irradiance_caching", HERE)

# %% [markdown]
# ## Smaller a, more records, smaller error
#
# The cache fills in rounds: interpolate where it is valid, make records where it is not.
# Records crowd where the irradiance changes fast (here R is the same for all, so they
# spread evenly; in the renderer R_i is the distance to nearby surfaces, and records crowd
# in corners).

# %%
fig, axes = plt.subplots(1, 4, figsize=(18, 4.3))
for ax, a in zip(axes, (0.4, 0.2, 0.1)):
    e, truth, n = _fill(fns.interpolate_irradiance, a, 0)
    rng = np.random.default_rng(0)
    point = np.column_stack([rng.uniform(0, SIDE, (2500, 2)), np.zeros(2500)])
    err = e[:, 0] / truth[:, 0] - 1
    sc = ax.scatter(point[:, 0], point[:, 1], c=err, s=6, cmap="coolwarm", vmin=-0.3, vmax=0.3)
    ax.set_title(f"a = {a}: {n} records\n99% of errors < {100 * np.quantile(np.abs(err), 0.99):.0f}%", fontsize=10)
    ax.set_aspect("equal")
fig.colorbar(sc, ax=axes[:3], label="relative error of the interpolated irradiance")

# %% [markdown]
# ## The Box's indirect light through your cache
#
# The renderer's irradiance cache finds each point's nearest records with a kd-tree and
# hands them to the pipeline's `interpolate_irradiance` stage; this pipeline holds yours and
# your `ward_weight` (as `photonlab render box --use exercise.py` would). Where your
# interpolation leaves a point uncovered, the renderer makes a record there.

# %%
from photonlab.pipeline import Pipeline  # noqa: E402
from photonlab.render.renderer import render, settings_for  # noqa: E402
from photonlab.render.tonemap import auto_exposure, to_srgb  # noqa: E402

yours = Pipeline(ward_weight=fns.ward_weight, interpolate_irradiance=fns.interpolate_irradiance)
result = render("box", settings_for("draft", width=48, height=48, n_global=20_000, n_caustic=5_000,
                                    terms=("indirect",)), pipeline=yours)
axes[3].imshow(to_srgb(result.image, auto_exposure(result.image)))
axes[3].set_title(f"the Box's indirect term, your cache\n({len(result.cache_points)} records)", fontsize=10)
axes[3].axis("off")
out = figure_path("irradiance_caching.png", HERE)
fig.savefig(out, dpi=72)
print("saved", out)

# %% [markdown]
# Now run `photonlab check irradiance_caching`. The renderer's own cache
# (`photonlab.render.irradiance_cache`) does the same with a kd-tree over the records.
