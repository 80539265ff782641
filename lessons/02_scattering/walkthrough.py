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
# # Lesson 02 — Photon scattering
#
# Photons reflect like rays, $\vec\omega_r = -2(\vec\omega\cdot\vec n)\vec n + \vec\omega$,
# refract by Snell's law, $\eta_1\sin\theta_1 = \eta_2\sin\theta_2$, and glass splits them
# by the Fresnel reflectance $F$.

# %%
import matplotlib.pyplot as plt
import numpy as np

from photonlab.grading.lesson_tools import exercise_or_reference, figure_path

HERE = globals().get("__file__")
fns = exercise_or_reference("02_scattering", HERE)

# %% [markdown]
# ## Rays at a surface
#
# Photons come down onto the surface $y = 0$ (normal $+y$) at angles from 10° to 80°; the
# left panel draws them with their reflections and refractions into glass, the middle one
# the same from inside the glass, where beyond the critical angle $\arcsin(1/1.5) \approx
# 41.8°$ no refracted ray exists.

# %%
angles = np.radians(np.linspace(10, 80, 8))
d = np.stack([np.sin(angles), -np.cos(angles), np.zeros_like(angles)], axis=1)
n = np.tile([0.0, 1.0, 0.0], (len(d), 1))
fig, ax = plt.subplots(1, 3, figsize=(13, 4))
for panel, eta, title in ((0, 1 / 1.5, "air → glass"), (1, 1.5, "glass → air")):
    r = fns.reflect(d, n)
    t, tir = fns.refract(d, n, np.full(len(d), eta))
    for i in range(len(d)):
        c = plt.cm.viridis(i / len(d))
        ax[panel].plot([-d[i, 0], 0], [-d[i, 1], 0], color=c)
        ax[panel].plot([0, r[i, 0]], [0, r[i, 1]], color=c, ls=":")
        if not tir[i]:
            ax[panel].plot([0, t[i, 0]], [0, t[i, 1]], color=c, ls="--")
    ax[panel].axhline(0, color="k")
    ax[panel].set_aspect("equal")
    ax[panel].set_title(f"{title}: incoming, reflected (:), refracted (--)")

# %% [markdown]
# ## The Fresnel reflectance
#
# $F = (r_s^2 + r_p^2)/2$; head-on, glass reflects $((1 - 1.5)/(1 + 1.5))^2 = 4\%$.

# %%
cos_i = np.linspace(0.001, 1, 200)
for eta, label in ((1 / 1.5, "air → glass"), (1.5, "glass → air")):
    ax[2].plot(np.degrees(np.arccos(cos_i)), fns.fresnel(cos_i, np.full(200, eta)), label=label)
ax[2].set_xlabel("angle of incidence (°)")
ax[2].set_ylabel("F")
ax[2].legend()
ax[2].set_title("Fresnel reflectance")
fig.tight_layout()
out = figure_path("scattering.png", HERE)
fig.savefig(out, dpi=72)
print("saved", out)

# %% [markdown]
# Now run `photonlab check scattering`.
