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
# # Lesson 09 — Ambient occlusion
#
# A rendering trick, not a solution of the rendering equation: the fraction of
# cosine-weighted rays that travel a maximum distance without hitting anything,
# $AO(x) = \frac1N\sum_i V(x, \omega_i, d_{max})$, shades a surface as if a uniform sky lit
# it. This walkthrough uses *your* function (the reference's until yours is filled in).

# %%
import matplotlib.pyplot as plt
import numpy as np

from photonlab.grading.lesson_tools import exercise_or_reference, figure_path

HERE = globals().get("__file__")
fns = exercise_or_reference("09_ambient_occlusion", HERE)
rng = np.random.default_rng(0)

# %% [markdown]
# ## A floor in front of a wall
#
# A wall at x = 0 and the floor in front of it. At distance D from the wall, with
# $c = D/d_{max} < 1$, the blocked fraction of cosine-weighted rays is
# $(\arccos c - c\sqrt{1 - c^2})/\pi$ — not $(1 - c)/2$ as for uniform directions.

# %%
def wall(o, d):
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -o[:, 0] / d[:, 0]
    return np.where(t > 0, t, np.inf)


D = np.linspace(0.0, 1.2, 61)
point = np.column_stack([D, np.zeros_like(D), np.zeros_like(D)])
up = np.tile([0.0, 0.0, 1.0], (len(D), 1))
c = np.clip(D / 1.0, 0, 1)
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
ax = axes[0]
for n in (4, 16, 256):
    ax.plot(D, fns.ambient_occlusion(point, up, wall, n, 1.0, rng), lw=1, label=f"N = {n}")
ax.plot(D, 1 - (np.arccos(c) - c * np.sqrt(1 - c**2)) / np.pi, "k", lw=2, label="exact, cosine-weighted")
ax.plot(D, 1 - (1 - c) / 2, "k:", lw=1.5, label="uniform directions would give")
ax.set_xlabel("distance from the wall / max_distance")
ax.set_ylabel("AO")
ax.legend(fontsize=8)
ax.set_title("ambient occlusion in front of a wall")

# %% [markdown]
# ## The Box, shaded by ambient occlusion with your function
#
# The renderer's `method="ao"` calls the pipeline's `ambient_occlusion` stage at every point
# the eye sees; this pipeline holds yours (as `photonlab render box --method ao --use
# ambient_occlusion=exercise.py` would). Creases and contacts darken.

# %%
from photonlab.pipeline import Pipeline  # noqa: E402
from photonlab.render.renderer import render, settings_for  # noqa: E402

result = render("box", settings_for("draft", width=64, height=64, method="ao", ao_rays=16),
                pipeline=Pipeline(ambient_occlusion=fns.ambient_occlusion))
axes[1].imshow(np.clip(result.image[..., 0], 0, 1), cmap="gray", vmin=0, vmax=1)
axes[1].set_title("the Box, AO with your ambient_occlusion")
axes[1].axis("off")
fig.tight_layout()
out = figure_path("ambient_occlusion.png", HERE)
fig.savefig(out, dpi=72)
print("saved", out)

# %% [markdown]
# Now run `photonlab check ambient_occlusion`.
