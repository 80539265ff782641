"""Wrong: a mixture not normalised by w1 + w2 (r = random() < w1)."""
from _brdf import make

EXPECT = {"choice_frequency": "not normalised by w1 + w2"}

sample_brdf = make(normalise=False)
