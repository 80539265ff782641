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
# # Lesson 05 — Photon storage and the kd-tree
#
# Photons are stored at diffuse surfaces: every one in the global map ($L\{S|D\}^*D$), the
# ones that came by specular surfaces only in the caustics map ($LS^+D$). The renderer then
# asks, again and again, for the k photons nearest to a point: a balanced kd-tree answers.

# %%
import matplotlib.pyplot as plt
import numpy as np

from photonlab.grading.lesson_tools import exercise_or_reference, figure_path
from photonlab.grading.scenes import box
from photonlab.photonmap import BalancedKDTree
from photonlab.pipeline import Pipeline
from photonlab.tracer import trace_photons

HERE = globals().get("__file__")
fns = exercise_or_reference("05_storage", HERE)

# %% [markdown]
# ## The two maps of the Box
#
# The Box traced with your storage rule; seen from above, the caustics map shows the glass
# sphere's focused light on the floor.

# %%
maps = trace_photons(box(), 20_000, 10_000, rng=0, pipeline=Pipeline(storage=fns.store_photon))
g, c = maps.global_map, maps.caustic_map
print(f"global map: {len(g)} photons; caustics map: {len(c)} photons")

# %% [markdown]
# ## The k nearest photons
#
# A heap-layout tree over photons on a plane, and the 20 nearest photons of one point.

# %%
rng = np.random.default_rng(0)
photons = np.column_stack([rng.random(3000), rng.random(3000), np.zeros(3000)])
tree = BalancedKDTree(photons)
point = np.array([[0.5, 0.5, 0.0]])
dist2, index = fns.locate_photons(tree, point, 20, np.inf)

fig, ax = plt.subplots(1, 3, figsize=(13, 4))
floor = g.position[:, 1] < 1
ax[0].scatter(g.position[floor, 0], g.position[floor, 2], s=0.5)
ax[0].set_title("global map on the floor")
cf = c.position[:, 1] < 1
ax[1].scatter(c.position[cf, 0], c.position[cf, 2], s=0.5, color="tab:orange")
ax[1].set_title("caustics map on the floor")
ax[2].scatter(photons[:, 0], photons[:, 1], s=1, color="0.7")
found = index[0][index[0] >= 0]
ax[2].scatter(photons[found, 0], photons[found, 1], s=8, color="tab:red")
ax[2].add_patch(plt.Circle(point[0, :2], np.sqrt(dist2[0, -1]), fill=False))
ax[2].set_xlim(0.3, 0.7)
ax[2].set_ylim(0.3, 0.7)
ax[2].set_title("the 20 nearest photons")
for a in ax:
    a.set_aspect("equal")
fig.tight_layout()
out = figure_path("storage.png", HERE)
fig.savefig(out, dpi=72)
print("saved", out)

# %% [markdown]
# Now run `photonlab check storage`.
