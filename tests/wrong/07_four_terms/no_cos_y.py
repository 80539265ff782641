"""Wrong: the cosine at the light is missing."""
import numpy as np
from _four import make

EXPECT = {"square_light": "cosine at the light"}

direct_irradiance, final_gather = make(cos_y=False)
