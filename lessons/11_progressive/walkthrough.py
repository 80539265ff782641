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

from photonlab.grading.lesson_tools import exercise_or_reference, figure_path

HERE = globals().get("__file__")
fns = exercise_or_reference("11_progressive", HERE)

# %% [markdown]
# ## A plane whose irradiance is known
#
# Photons land on the square $[-1, 1]^2$ with density $\propto 1 + a x^2$ (a = 4), so the
# exact radiance is known everywhere. A disk of radius R centred at x holds on average
# $\pi R^2 (1 + a (x^2 + R^2/4))$ in those units: a disk of fixed radius over-estimates by
# $a R^2/4$ however many photons come. Here each pass brings exactly that average count (no
# noise, only the bias): the progressive update shrinks R, and the bias goes with it. Real
# counts add noise on top, which the growing N averages away.

# %%
A, PHOTONS, R0, ALBEDO = 4.0, 1000, 0.25, np.array([0.8, 0.5, 0.2])
Z = 4 + 4 * A / 3                        # the density's integral over the square
x = np.array([0.0, 0.3, 0.6])            # three points along the curve
truth = ALBEDO[0] / np.pi * (1 + A * x**2) / Z


def fixed(radius, count, flux, new_count, new_flux, alpha):
    """Photon mapping's disk: every photon kept, the radius never shrinks."""
    return radius, count + new_count, flux + new_flux


passes = np.arange(1, 1001)
fig, axes = plt.subplots(1, 2, figsize=(11, 4))
ax = axes[0]
for name, update, style in (("progressive (yours)", fns.sppm_update, "-"), ("fixed radius", fixed, "--")):
    radius, count, flux = np.full(len(x), R0), np.zeros(len(x)), np.zeros((len(x), 3))
    error = []
    for k in passes:
        m = PHOTONS * np.pi * radius**2 * (1 + A * (x**2 + radius**2 / 4)) / Z
        radius, count, flux = update(radius, count, flux, m, m[:, None] * ALBEDO / np.pi, 0.7)
        error.append(100 * (fns.sppm_radiance(flux, radius, k * PHOTONS)[:, 0] / truth - 1))
    for i, e in enumerate(np.array(error).T):
        ax.semilogx(passes, e, style, color=f"C{i}", label=f"{name}, x = {x[i]}")
ax.set_xlabel("passes")
ax.set_ylabel("error against the exact radiance (%)")
ax.legend(fontsize=7)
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

result = render("box", width=32, height=32, spp=1, method="sppm", iterations=4, photons_per_iteration=10_000,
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
