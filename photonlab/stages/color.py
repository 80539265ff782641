"""Colour constants shared by the stages, the renderer, the figures and the grader."""

import numpy as np

#: Luminance weights of linear sRGB (Rec. 709): ``Y = RGB @ LUMINANCE``. Where a photon's
#: or a light's RGB power must become one number (the light picked by power, a
#: brightness compared, an image's exposure), it is this weighted sum.
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
LUMINANCE.flags.writeable = False
