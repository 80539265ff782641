"""Wrong: u where √u belongs in the diffuse direction."""
from _brdf import make

EXPECT = {"diffuse_directions": "sin θ = u"}

sample_brdf = make(hemisphere="u")
