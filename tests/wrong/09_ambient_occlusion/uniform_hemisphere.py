"""Wrong: rays uniform over the hemisphere."""
from _ao import make

EXPECT = {"wall": "uniform over the hemisphere", "directions": "uniform over the hemisphere"}

ambient_occlusion = make(cosine=False)
