"""Correct: gather rays not stratified, direct samples drawn in one batch."""
import numpy as np
from _four import make

EXPECT = {}

direct_irradiance, final_gather = make()
