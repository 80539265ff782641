"""Wrong: directions uniform in the hemisphere instead of cosine-weighted."""
from _brdf import make

EXPECT = {"diffuse_directions": "uniform in the hemisphere, not cosine-weighted"}

sample_brdf = make(hemisphere="uniform")
