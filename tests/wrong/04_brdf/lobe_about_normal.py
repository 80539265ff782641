"""Wrong: the glossy lobe about the normal instead of the mirror direction."""
from _brdf import make

EXPECT = {"glossy_lobe": "centred on the normal"}

sample_brdf = make(lobe_axis="normal")
