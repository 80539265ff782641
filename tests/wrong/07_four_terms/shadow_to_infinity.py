"""Wrong: shadow rays tested to infinity, not to the light."""
import numpy as np
from _four import make

EXPECT = {"shadow": "occluder beyond the light shadows it"}

direct_irradiance, final_gather = make(use_distance=False)
