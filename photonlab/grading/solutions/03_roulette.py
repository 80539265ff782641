"""Reference solution of lesson 03: the reference Russian roulette."""

from photonlab.stages.roulette import russian_roulette  # noqa: F401
