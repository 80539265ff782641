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
# # Lesson 07 — Rendering the four terms
#
# The rendering equation, split as on the slide *Rendering Equation Solution*:
#
# $L_r = \int f_r L_{i,l} \cos\theta\,d\omega + \int f_{r,s} (L_{i,c} + L_{i,d}) \cos\theta\,d\omega
# + \int f_{r,d} L_{i,c} \cos\theta\,d\omega + \int f_{r,d} L_{i,d} \cos\theta\,d\omega$
#
# direct light, specular reflection, caustics, indirect light. This walkthrough draws the
# first and the last with *your* estimators (the reference's until yours are filled in),
# then the four terms of the Box from the renderer, with your estimators plugged in.

# %%
import matplotlib.pyplot as plt
import numpy as np

from photonlab.grading.lesson_tools import exercise_or_reference, figure_path
from photonlab.grading.suites.four_terms import CORNER, EDGE_U, EDGE_V, _vertices, polygon_irradiance

HERE = globals().get("__file__")
fns = exercise_or_reference("07_four_terms", HERE)
rng = np.random.default_rng(0)

# %% [markdown]
# ## Direct light: a square light over the floor
#
# Shadow rays to N points on the light, $E = \frac{A}{N}\sum L_e V \cos\theta_x\cos\theta_y / d^2$,
# against Lambert's exact polygon formula. A half-wall at half height hides part of the light.

# %%
x = np.linspace(-1.5, 1.5, 121)
point = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
normal = np.tile([0.0, 0.0, 1.0], (len(x), 1))
always = lambda o, d, t: np.ones(len(o), dtype=bool)       # noqa: E731


def half_wall(o, d, t):
    s = (0.5 - o[:, 2]) / d[:, 2]
    q = o + s[:, None] * d
    return ~((s > 0) & (s < t) & (q[:, 0] < 0))


fig, axes = plt.subplots(1, 3, figsize=(14, 4))
ax = axes[0]
for n in (1, 4, 16):
    e = fns.direct_irradiance(point, normal, CORNER, EDGE_U, EDGE_V, np.ones(3), always, n, rng)
    ax.plot(x, e[:, 0], lw=1, label=f"N = {n}")
ax.plot(x, polygon_irradiance(point, normal, _vertices())[:, 0], "k", lw=2, label="exact (Lambert)")
e = fns.direct_irradiance(point, normal, CORNER, EDGE_U, EDGE_V, np.ones(3), half_wall, 64, rng)
ax.plot(x, e[:, 0], "C3--", lw=1.5, label="half-wall, N = 64")
ax.set_xlabel("x on the floor")
ax.set_ylabel("irradiance")
ax.set_title("direct light from a square light")
ax.legend(fontsize=8)

# %% [markdown]
# ## Indirect light: final gathering
#
# Cosine-weighted gather rays, $E = \frac{\pi}{N}\sum_i L_i$. With the incoming radiance
# $L(\omega) = 1 + 3\cos\theta$ the irradiance is $3\pi$; the spread shrinks as $1/\sqrt N$.

# %%
ax = axes[1]
pts = rng.random((2000, 3))
up = np.tile([0.0, 0.0, 1.0], (2000, 1))
sky = lambda o, d: (1 + 3 * np.clip(d[:, 2], 0, None))[:, None] * np.ones(3)   # noqa: E731
for n in (4, 16, 64, 256):
    e = fns.final_gather(pts, up, sky, n, rng)[:, 0]
    ax.hist(e / (3 * np.pi), bins=60, range=(0.6, 1.4), histtype="step", label=f"N = {n}")
ax.axvline(1, color="k")
ax.set_xlabel("gathered E / exact")
ax.set_title("final gathering")
ax.legend(fontsize=8)

# %% [markdown]
# ## The four terms of the Box, with your estimators
#
# The renderer computes each term where Jensen does: shadow rays, the mirror and glass
# recursion, the caustics map, final gathering from the global map. They add up. It calls
# the stages of a `Pipeline`; this one holds your `direct_irradiance` (every square light's
# shadow rays) and your `final_gather` (every irradiance-cache record's gather rays), as
# `photonlab render box --use direct_irradiance=exercise.py` would.

# %%
from photonlab.pipeline import Pipeline  # noqa: E402
from photonlab.render.renderer import render, settings_for  # noqa: E402
from photonlab.render.tonemap import auto_exposure, to_srgb  # noqa: E402

yours = Pipeline(direct_irradiance=fns.direct_irradiance, final_gather=fns.final_gather)
result = render("box", settings_for("draft", width=48, height=48, n_global=20_000, n_caustic=5_000),
                pipeline=yours)
strip = np.concatenate([result.terms[t] for t in ("direct", "specular", "caustics", "indirect")] + [result.image],
                       axis=1)
ax = axes[2]
ax.imshow(to_srgb(strip, auto_exposure(result.image)))
ax.set_title("direct | specular | caustics | indirect | sum\n(your direct_irradiance and final_gather)")
ax.axis("off")
fig.tight_layout()
out = figure_path("four_terms.png", HERE)
fig.savefig(out, dpi=72)
print("saved", out)

# %% [markdown]
# Now run `photonlab check four_terms`.
