"""Wrong: the glossy lobe drawn with cos α = u^(1/n)."""
from _brdf import make

EXPECT = {"glossy_lobe": "u^(1/n)"}

sample_brdf = make(lobe_power="n")
