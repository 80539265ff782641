"""Wrong: independent samples over the light (only the variance test fails)."""
import numpy as np
from _four import make

EXPECT = {"stratified": "vary as much as independent samples"}

direct_irradiance, final_gather = make(stratify=False)
