"""Wrong: the gather is the mean of L, not π times it."""
import numpy as np
from _four import make

EXPECT = {"gather_cosine": "π times too small", "furnace": "π times too small"}

direct_irradiance, final_gather = make(gather_factor=1.0)
