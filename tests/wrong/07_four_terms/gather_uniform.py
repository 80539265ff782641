"""Wrong: uniform gather directions with the cosine-weighted estimator."""
import numpy as np
from _four import make

EXPECT = {"gather_cosine": "uniform over the hemisphere"}

direct_irradiance, final_gather = make(gather_uniform=True)
