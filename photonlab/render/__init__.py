"""The rendering pass: the radiance estimate and the four terms of the rendering equation.

- :mod:`.estimate`  the radiance estimate from the k nearest photons (slide "Features")
"""
