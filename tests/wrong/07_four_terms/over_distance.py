"""Wrong: divided by the distance, not its square."""
import numpy as np
from _four import make

EXPECT = {"square_light": "divided by the distance |x − y| instead of its square"}

direct_irradiance, final_gather = make(power=1)
