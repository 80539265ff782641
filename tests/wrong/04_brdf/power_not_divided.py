"""Wrong: the chosen component's power not divided by its probability."""
from _brdf import make

EXPECT = {"choice_power": "not divided by the probability"}

sample_brdf = make(divide=False)
