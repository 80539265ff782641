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
# # Lesson 11 — Progressive photon mapping
#
# Jensen's estimate averages the photons over a disk of fixed size: blur that no number of
# photons removes. Progressive photon mapping keeps a radius R, a count N and a flux τ at
# every visible point and shrinks the disk pass after pass,
# $N' = N + \alpha M$, $R' = R\sqrt{(N + \alpha M)/(N + M)}$, $\tau' = (\tau + \Phi_M) R'^2/R^2$,
# and estimates $L = \tau / (\pi R^2 N_e)$. This walkthrough uses *your* functions (the
# reference's until yours are filled in).

# %%
import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial import cKDTree

from photonlab.grading.lesson_tools import exercise_or_reference, figure_path

HERE = globals().get("__file__")
fns = exercise_or_reference("11_progressive", HERE)
rng = np.random.default_rng(0)

# %% [markdown]
# ## A plane whose irradiance is known
#
# Photons land on the square $[-1, 1]^2$ with density $\propto 1 + 4x^2$, so the exact
# radiance is known everywhere. A disk of fixed radius R over-estimates where the density
# curves up (by $a R^2/4$ relative at x = 0): that bias stays however many photons come.
# The progressive update shrinks R, and the bias goes with it.

# %%
A, PHOTONS, R0, ALBEDO = 4.0, 3000, 0.25, np.array([0.8, 0.5, 0.2])
point = rng.uniform(-0.5, 0.5, (120, 2))
truth = ALBEDO[0] / np.pi * (1 + A * point[:, 0] ** 2) / (4 + 4 * A / 3)


def photons(n, k):
    """The photons of pass k (the same for both methods)."""
    rng = np.random.default_rng(k)
    p = rng.uniform(-1, 1, (3 * n, 2))
    return p[rng.random(3 * n) * (1 + A) < 1 + A * p[:, 0] ** 2][:n]


def fixed(radius, count, flux, new_count, new_flux, alpha):
    """Photon mapping's disk: every photon kept, the radius never shrinks."""
    return radius, count + new_count, flux + new_flux


curves = {}
for name, update in (("progressive (yours)", fns.sppm_update), ("fixed radius", fixed)):
    radius, count, flux = np.full(len(point), R0), np.zeros(len(point)), np.zeros((len(point), 3))
    bias = []
    for k in range(1, 49):
        # Every photon carries the same flux: the count within R is all a point needs.
        m = cKDTree(photons(PHOTONS, k)).query_ball_point(point, radius, return_length=True).astype(float)
        radius, count, flux = update(radius, count, flux, m, m[:, None] * ALBEDO / np.pi, 0.7)
        L = fns.sppm_radiance(flux, radius, k * PHOTONS)[:, 0]
        bias.append(100 * (L / truth - 1).mean())
    curves[name] = bias

fig, axes = plt.subplots(1, 2, figsize=(11, 4))
ax = axes[0]
for name, bias in curves.items():
    ax.plot(np.arange(1, 49), bias, label=name)
ax.axhline(0, color="k", lw=0.8)
ax.set_xlabel("passes")
ax.set_ylabel("mean error against the exact radiance (%)")
ax.legend(fontsize=8)
ax.set_title("the fixed disk's bias stays; the progressive one's falls")

# %% [markdown]
# ## The Box, by progressive photon mapping with your functions
#
# `method="sppm"` finds the visible points with the eye pass, traces a fresh photon map per
# pass with the tracing stages, and calls the pipeline's `sppm_update` and `sppm_radiance`
# (as `photonlab render box --method sppm --use exercise.py` would). The direct light comes
# from shadow rays, as in the four terms; the photons bring the caustics and the indirect
# light.

# %%
from photonlab.pipeline import Pipeline  # noqa: E402
from photonlab.render.renderer import render  # noqa: E402
from photonlab.render.tonemap import auto_exposure, to_srgb  # noqa: E402

result = render("box", width=32, height=32, spp=2, method="sppm", iterations=4, photons_per_iteration=20_000,
                workers=1, pipeline=Pipeline(sppm_update=fns.sppm_update, sppm_radiance=fns.sppm_radiance))
axes[1].imshow(to_srgb(result.image, auto_exposure(result.image)))
axes[1].set_title("the Box, 4 passes with your update")
axes[1].axis("off")
fig.tight_layout()
out = figure_path("progressive.png", HERE)
fig.savefig(out, dpi=72)
print("saved", out)

# %% [markdown]
# Now run `photonlab check progressive`.
