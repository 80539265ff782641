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
# # Lesson 06 — The radiance estimate
#
# $L_r(x, \vec\omega) \approx \sum_p f_r(x, \vec\omega_p, \vec\omega)\,\dfrac{\Delta\Phi_p}{\pi r^2}$
# over the k photons nearest to x. Under a point light of flux Φ at height h the
# irradiance is known: $E(d) = \Phi h / (4\pi (h^2 + d^2)^{3/2})$.

# %%
import matplotlib.pyplot as plt
import numpy as np

from photonlab.grading.lesson_tools import exercise_or_reference, figure_path
from photonlab.photonmap import PhotonMap

HERE = globals().get("__file__")
fns = exercise_or_reference("06_radiance_estimate", HERE)
rng = np.random.default_rng(0)

# %% [markdown]
# The photons a point light at height 1 sends onto the plane $z = 0$.

# %%
n_emit, h = 400_000, 1.0
d = rng.standard_normal((n_emit, 3))
d /= np.linalg.norm(d, axis=1, keepdims=True)
d = d[d[:, 2] < 0]
pos = np.array([0, 0, h]) + (-h / d[:, 2])[:, None] * d
flux = 4 * np.pi
pm = PhotonMap(pos, d, np.full((len(d), 3), flux / n_emit))

x = np.linspace(-2, 2, 200)
points = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
normal = np.tile([0.0, 0.0, 1.0], (len(x), 1))
rho = np.full((len(x), 3), np.pi)       # ρ = π, so L = E
fig, ax = plt.subplots(figsize=(7, 4))
for k in (10, 50, 400):
    L = fns.radiance_estimate(pm, points, normal, rho, k, np.inf, "none", 1.0)
    ax.plot(x, L[:, 0], lw=1, label=f"k = {k}")
ax.plot(x, flux * h / (4 * np.pi * (h**2 + x**2) ** 1.5), "k", lw=2, label="analytic")
ax.set_xlabel("distance along the plane")
ax.set_ylabel("irradiance")
ax.legend()
ax.set_title("radiance estimate under a point light")
fig.tight_layout()
out = figure_path("radiance_estimate.png", HERE)
fig.savefig(out, dpi=72)
print("saved", out)

# %% [markdown]
# Few photons: noise. Many: blur (bias) where the irradiance curves. More photons shrink
# r, and both go away: the estimate is biased but consistent. Now run
# `photonlab check radiance_estimate`.
