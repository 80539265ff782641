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
# # Lesson 03 — Russian roulette
#
# $E\{X\} = p\cdot 0 + (1-p)\dfrac{E\{X\}}{1-p} = E\{X\}$: terminate unimportant photons
# and still get the right answer. With reflectance $R = 0.5$ and photons of 2 W, reflect
# 100 photons of 2 W instead of 200 photons of 1 W.

# %%
import matplotlib.pyplot as plt
import numpy as np

from photonlab.grading.lesson_tools import exercise_or_reference, figure_path
from photonlab.grading.scenes import closed_box
from photonlab.pipeline import Pipeline
from photonlab.tracer import trace_photons

HERE = globals().get("__file__")
fns = exercise_or_reference("03_roulette", HERE)
rng = np.random.default_rng(0)

# %% [markdown]
# ## Survival frequency and power
#
# For grey surfaces of reflectance R from 0 to 1, the fraction of photons that survive
# should be R, and the mean power after the roulette R·Φ.

# %%
n = 200_000
r = rng.random(n)
refl = np.repeat(r[:, None], 3, axis=1)
event, scale = fns.russian_roulette(refl, np.zeros_like(refl), rng.random(n))
bins = np.linspace(0, 1, 21)
which = np.digitize(r, bins) - 1
freq = np.bincount(which, weights=event == 1, minlength=20)[:20] / np.bincount(which, minlength=20)[:20]
power = np.bincount(which, weights=np.where(event == 1, scale[:, 0], 0.0), minlength=20)[:20] / np.bincount(which, minlength=20)[:20]
mid = 0.5 * (bins[1:] + bins[:-1])

# %% [markdown]
# ## A closed box
#
# In a closed box every photon lands on a wall at every bounce, so the stored power is
# $\Phi(1 + \rho + \rho^2 + \dots) = \Phi/(1-\rho)$ in every channel.

# %%
albedo = (0.8, 0.5, 0.2)
scene = closed_box(albedo, flux=(1.0, 1.0, 1.0))
maps = trace_photons(scene, 30_000, rng=1, pipeline=Pipeline(roulette=fns.russian_roulette))
stored = maps.global_map.power.sum(axis=0)
print("stored power per channel:", stored, " expected:", 1 / (1 - np.array(albedo)))

fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
ax[0].plot(mid, freq, "o", label="survived")
ax[0].plot(mid, power, "s", label="mean power after")
ax[0].plot([0, 1], [0, 1], "k", lw=1)
ax[0].set_xlabel("reflectance R")
ax[0].legend()
ax[0].set_title("Russian roulette on grey surfaces")
ax[1].bar(["R", "G", "B"], stored, alpha=0.7, label="stored")
ax[1].plot(["R", "G", "B"], 1 / (1 - np.array(albedo)), "k_", ms=30, label="Φ/(1 − ρ)")
ax[1].legend()
ax[1].set_title("closed box, Φ = 1 per channel")
fig.tight_layout()
out = figure_path("roulette.png", HERE)
fig.savefig(out, dpi=72)
print("saved", out)

# %% [markdown]
# Now run `photonlab check roulette`.
