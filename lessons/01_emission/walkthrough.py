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
# # Lesson 01 — Photon emission
#
# A light of flux Φ emits N photons of power Φ/N each. This walkthrough draws the
# directions and starting points of your lights (the reference's until yours are filled
# in) against the densities they must follow.

# %%
import matplotlib.pyplot as plt
import numpy as np

from photonlab.grading.lesson_tools import exercise_or_reference, figure_path

HERE = globals().get("__file__")
fns = exercise_or_reference("01_emission", HERE)
rng = np.random.default_rng(0)
N = 100_000

# %% [markdown]
# ## The point light
#
# Uniform over the sphere means the density $1/(4\pi)$ per steradian: then $\cos\theta$ is
# uniform in $[-1, 1]$ and so is $z$.

# %%
o, d, p = fns.point_emission(np.zeros(3), np.array([4.0, 4.0, 4.0]), N, rng)
print("power of a photon:", p[0], "  total:", p.sum(axis=0))

# %% [markdown]
# ## The square light
#
# A diffuse square emits with radiance $L$ in every direction of its hemisphere, so the
# photons' directions have density $\cos\theta/\pi$ about the normal: $\cos\theta$ has
# density $2\cos\theta$. The slide's $d = (\cos v\sqrt u, \sin v\sqrt u, \sqrt{1-u})$ does
# exactly that.

# %%
corner, eu, ev = np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 1.0])
normal = np.cross(eu, ev)
o2, d2, p2 = fns.square_emission(corner, eu, ev, np.array([1.0, 1.0, 1.0]), N, rng)
cos_t = d2 @ normal

fig, ax = plt.subplots(1, 3, figsize=(12, 3.6))
ax[0].hist(d[:, 2], bins=40, density=True, alpha=0.7)
ax[0].axhline(0.5, color="k", lw=1, label="uniform: 1/2")
ax[0].set_title("point light: z of the directions")
ax[0].legend()
ax[1].hist(cos_t, bins=40, range=(-1, 1), density=True, alpha=0.7)
z = np.linspace(0, 1, 50)
ax[1].plot(z, 2 * z, "k", lw=1, label="cosine-weighted: 2 cos θ")
ax[1].set_title("square light: cos θ about the normal")
ax[1].legend()
ax[2].scatter(o2[:3000, 0], o2[:3000, 2], s=1)
ax[2].set_aspect("equal")
ax[2].set_title("square light: where photons start")
fig.tight_layout()
out = figure_path("emission.png", HERE)
fig.savefig(out, dpi=72)
print("saved", out)

# %% [markdown]
# Now run `photonlab check emission`.
