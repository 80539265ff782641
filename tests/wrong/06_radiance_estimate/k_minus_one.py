"""Wrong: the k-th photon sets the radius but is left out of the sum (k − 1 photons over the disk of the k-th)."""
from _estimate import make

EXPECT = {"uniform_density": "k − 1"}

radiance_estimate = make(drop_last=True)
