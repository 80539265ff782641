"""Wrong: an estimate divided by π r instead of π r²."""
from _estimate import make

EXPECT = {"uniform_density": "π r instead of π r²"}

radiance_estimate = make(area="pi r")
