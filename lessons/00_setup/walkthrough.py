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
# # Lesson 00 — Setting up: arrays of photons
#
# Run this file as a script (`python lessons/00_setup/walkthrough.py`) or open it as a
# notebook (`jupytext --to notebook walkthrough.py`, or JupyterLab with jupytext). It uses
# your functions from `exercise.py` once they are filled in, and the reference until then.

# %%
import matplotlib.pyplot as plt
import numpy as np

from photonlab.grading.lesson_tools import exercise_or_reference, figure_path

HERE = globals().get("__file__")
fns = exercise_or_reference("00_setup", HERE)

# %% [markdown]
# ## Rows are photons
#
# N photons are an (N, 3) array: row i is photon i. `normalize` divides each row by its own
# length, $\hat v_i = v_i / |v_i|$, with one NumPy expression and no loop.

# %%
v = np.array([[3.0, 0.0, 4.0], [0.0, 2.0, 0.0]])
print(fns.normalize(v))

# %% [markdown]
# ## Random numbers come from `rng`
#
# `cube_points(n, rng)` is the first line of the lecture's loop for a random direction,
# $x, y, z = 2\,\mathrm{random}() - 1$, for n points at once. Two generators of the same
# seed give the same points: that is what makes a run repeatable.

# %%
a = fns.cube_points(5, np.random.default_rng(1))
b = fns.cube_points(5, np.random.default_rng(1))
print("same seed, same points:", np.array_equal(a, b))

# %% [markdown]
# ## A preview of lesson 01
#
# Normalising points of the cube gives directions, but not uniform ones: the cube's
# corners are farther away, so more points lie in their direction. The lecture keeps only
# the points inside the unit sphere first (the rejection loop).

# %%
p = fns.cube_points(20_000, np.random.default_rng(2))
d = fns.normalize(p)
inside = (p**2).sum(axis=1) <= 1
fig, ax = plt.subplots(1, 3, figsize=(11, 3.6))
ax[0].scatter(p[:2000, 0], p[:2000, 1], s=1)
ax[0].set_title("cube_points (x, y)")
ax[1].hist(np.abs(d).max(axis=1), bins=40, density=True, alpha=0.6, label="all points")
ax[1].hist(np.abs(fns.normalize(p[inside])).max(axis=1), bins=40, density=True, alpha=0.6, label="inside the sphere")
ax[1].set_title("max |coordinate| of the directions")
ax[1].legend()
ax[2].scatter(d[:3000, 0], d[:3000, 1], s=1, c=np.abs(d[:3000]).max(axis=1), cmap="viridis")
ax[2].set_title("normalised points (x, y)")
for a_ in (ax[0], ax[2]):
    a_.set_aspect("equal")
fig.tight_layout()
out = figure_path("setup.png", HERE)
fig.savefig(out, dpi=72)
print("saved", out)

# %% [markdown]
# Now run `photonlab check setup`.
