"""Wrong: s = ⌈√N⌉ strata per side, so for N not a square the N samples fill only the
first N cells of the s × s grid and part of the light is never sampled (right for
N = 16, the visible tests' count)."""
from _four import make

EXPECT = {"direct_domain": "do not cover the lights uniformly"}

direct_irradiance, final_gather = make(ceil_strata=True)
