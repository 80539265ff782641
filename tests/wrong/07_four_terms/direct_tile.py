"""Wrong: the shading points of the shadow rays are laid out with np.tile but the samples
as if by np.repeat, so each point's estimate uses other points' positions. Every visible
test has points whose light is alike; the mean over many points hardly moves."""
from _four import make

EXPECT = {"direct_domain": "np.tile mixes the points up"}

direct_irradiance, final_gather = make(direct_tile=True)
