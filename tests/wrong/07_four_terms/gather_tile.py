"""Wrong: the gather rays' origins are built with np.tile but the answers averaged as if
built with np.repeat, so each point averages the radiance of other points' rays. Every
visible test's incoming radiance is the same at every point, so it passes them all."""
from _four import make

EXPECT = {"gather_domain": "mixes the points up"}

direct_irradiance, final_gather = make(gather_tile=True)
