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
# # Lesson 04 — Sampling a BRDF
#
# $f_r = w_1 f_{r,d} + w_2 f_{r,s}$: one uniform number $r = \mathrm{random}()\,(w_1 + w_2)$
# picks the diffuse component when $r < w_1$, the specular one otherwise.

# %%
import matplotlib.pyplot as plt
import numpy as np

from photonlab.grading.lesson_tools import exercise_or_reference, figure_path

HERE = globals().get("__file__")
fns = exercise_or_reference("04_brdf", HERE)
rng = np.random.default_rng(0)
n = 100_000

# %% [markdown]
# Photons arrive at 45° onto a floor (normal $+y$) that is half diffuse, half glossy
# (Phong exponent 30): weights $w = (1, 1)$.

# %%
d = np.tile([np.sqrt(0.5), -np.sqrt(0.5), 0.0], (n, 1))
normal = np.tile([0.0, 1.0, 0.0], (n, 1))
out_d, scale, spec = fns.sample_brdf(d, normal, np.full((n, 3), 0.4), np.full((n, 3), 0.4),
                                     np.tile([1.0, 1.0], (n, 1)), np.full(n, 30.0), rng)
print("specular fraction:", spec.mean(), " mean power scale:", scale.mean(axis=0))

fig, ax = plt.subplots(1, 2, figsize=(10, 4))
ax[0].hist(out_d[~spec, 1], bins=40, range=(0, 1), density=True, alpha=0.7)
z = np.linspace(0, 1, 50)
ax[0].plot(z, 2 * z, "k", lw=1, label="2 cos θ")
ax[0].set_title("diffuse photons: cos θ about the normal")
ax[0].legend()
ax[1].scatter(out_d[spec][:3000, 0], out_d[spec][:3000, 1], s=1, label="glossy")
ax[1].scatter(out_d[~spec][:3000, 0], out_d[~spec][:3000, 1], s=1, alpha=0.3, label="diffuse")
ax[1].plot([-np.sqrt(0.5), 0], [np.sqrt(0.5), 0], "k", label="incoming")
ax[1].set_aspect("equal")
ax[1].legend(markerscale=8)
ax[1].set_title("reflected directions (x, y)")
fig.tight_layout()
out = figure_path("brdf.png", HERE)
fig.savefig(out, dpi=72)
print("saved", out)

# %% [markdown]
# Now run `photonlab check brdf`.
